# Every Python keyword that two or more functions take is in docs/vocabulary.md's table with
# exactly those functions (the CLI side is Interface.SharedOptionsAreTheVocabularyTable).
import os
import re

import qsphere

FORMER = {"tol", "count", "normals"}  # accepted with a DeprecationWarning (the table's "Former names")


def vocabulary():
    path = os.path.join(os.environ["QSPHERE_SOURCE"], "docs", "vocabulary.md")
    rows, table = {}, False
    for line in open(path, encoding="utf-8"):
        if line.startswith("| option |"):
            table = True
            continue
        if not table:
            continue
        if not line.startswith("|"):
            break
        if line.startswith("|---"):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        keyword = cells[1].strip("`")
        if keyword:
            rows[keyword] = {f.strip() for f in cells[4].split(",") if f.strip()}
    return rows


def keywords(f):
    first = f.__doc__.strip().split("\n")[0]
    m = re.match(r"[\w.]+\((.*)\)", first)
    names = []
    for arg in re.split(r",\s*(?![^\[]*\])", m.group(1)):
        name = arg.split(":")[0].strip()
        if name and name not in ("self", "*args", "**kwargs"):
            names.append(name)
    # optimize takes its remaining options as keywords, listed in its docstring.
    extra = re.search(r"keywords (.*?) as its flags", f.__doc__.replace("\n", " "))
    if extra:
        listed = re.sub(r"\([^)]*\)", "", extra.group(1))
        names += [w.strip() for w in listed.split(",") if re.fullmatch(r"\s*[a-z_]+\s*", w)]
    return names


def test_shared_keywords_are_the_vocabulary_table():
    functions = {n: getattr(qsphere, n) for n in dir(qsphere) if not n.startswith("_") and callable(getattr(qsphere, n))
                 and getattr(getattr(qsphere, n), "__doc__", None) and n not in ("Particle", "Scene")}
    functions["Scene.load"] = qsphere.Scene.load
    functions["Scene.parse"] = qsphere.Scene.parse
    used = {}
    for name, f in functions.items():
        for k in keywords(f):
            if k not in FORMER:
                used.setdefault(k, set()).add(name)
    table = vocabulary()
    assert len(table) > 15
    for k, where in used.items():
        if len(where) < 2 and k not in table:
            continue
        assert k in table, f"{k} is taken by {sorted(where)} but not in docs/vocabulary.md"
        assert where == table[k], f"{k}: the table lists {sorted(table[k])}, the module {sorted(where)}"
    for k in table:
        assert k in used, f"{k} is in the table but no function takes it"
