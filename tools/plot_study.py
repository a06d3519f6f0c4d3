#!/usr/bin/python3
"""Figures of `qsphere reproduce` (the paper's Figs 2b, 3, 4, 5, 6, 7; ours 8 and, with realisations, 9).

Usage: /usr/bin/python3 tools/plot_study.py RESULTS_DIR
Reads RESULTS_DIR/profiles/*.json, RESULTS_DIR/impacts/*/impacts.csv, the renders, the supports and
RESULTS_DIR/realisations.json when there; writes
RESULTS_DIR/figures/*.png and *.svg. Depths are /R, forces in N, durations in microseconds.
Needs Debian's python3-matplotlib (installed by tools/setup).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OUT = sys.argv[1]
FIG = os.path.join(OUT, "figures")
SAMPLES = [("reference", "reference (N=300)"), ("a", "a (N=160)"), ("b", "b (N=100)"), ("c", "c (N=80)"), ("d", "d (N=40)")]
COLOURS = {"reference": "black", "a": "tab:blue", "b": "tab:orange", "c": "tab:green", "d": "tab:red", "sphere": "tab:gray"}
plt.rcParams.update({"font.size": 10, "axes.grid": True, "grid.alpha": 0.3, "svg.hashsalt": "qsphere", "svg.fonttype": "none"})


def save(fig, name):
    fig.tight_layout()
    for ext in ("png", "svg"):
        tmp = os.path.join(FIG, f".{name}.tmp.{ext}")
        fig.savefig(tmp, dpi=150, metadata={"Date": None} if ext == "svg" else {"Software": None})
        os.replace(tmp, os.path.join(FIG, f"{name}.{ext}"))
    plt.close(fig)


def profile(name):
    with open(os.path.join(OUT, "profiles", f"{name}.json")) as f:
        j = json.load(f)
    return j["histogram_edges"], j["solid_angle"]["p"]


def column(name, key):
    with open(os.path.join(OUT, "impacts", name, "impacts.csv")) as f:
        return [float(r[key]) for r in csv.DictReader(f) if r["complete"] == "1"]


def step(ax, edges, p, **kw):
    ax.stairs(p, edges, **kw)


# Fig 2b: p(z) of the reference.
edges, p = profile("reference")
fig, ax = plt.subplots(figsize=(5, 3.5))
step(ax, edges, p, color="black", fill=True, alpha=0.25)
step(ax, edges, p, color="black", label="reference")
ax.set_xlabel("depth z / R")
ax.set_ylabel("probability p_j (solid-angle measure)")
ax.set_title("Fig. 2b: depth distribution of the reference")
save(fig, "fig2b_reference_pz")

# Fig 3: renders of a-d.
fig, axes = plt.subplots(1, 4, figsize=(12, 3.4))
for ax, (name, label) in zip(axes, SAMPLES[1:]):
    ax.imshow(plt.imread(os.path.join(FIG, f"render_{name}.png")))
    ax.set_title(label)
    ax.axis("off")
fig.suptitle("Fig. 3: optimised particles, subspheres coloured by radius")
save(fig, "fig3_particles")

# Fig 4: p(z) of a-d against the reference.
fig, ax = plt.subplots(figsize=(6, 4))
for name, label in SAMPLES:
    e, q = profile(name)
    step(ax, e, q, color=COLOURS[name], label=label, linewidth=2.0 if name == "reference" else 1.2)
ax.set_xlabel("depth z / R")
ax.set_ylabel("probability p_j (solid-angle measure)")
ax.set_title("Fig. 4: depth distributions, a-d against the reference")
ax.legend(loc="upper left", fontsize=8)
save(fig, "fig4_pz")

ALL = SAMPLES + [("sphere", "sphere")]

# Fig 5: number of contacts.
fig, ax = plt.subplots(figsize=(6.5, 4))
cmax = 1
data = {}
for name, _ in ALL:
    c = [int(v) for v in column(name, "contacts_max")]
    data[name] = c
    cmax = max(cmax, max(c) if c else 1)
width = 0.8 / len(ALL)
for i, (name, label) in enumerate(ALL):
    c = data[name]
    xs = list(range(1, cmax + 1))
    ys = [c.count(k) / max(1, len(c)) for k in xs]
    ax.bar([x + (i - len(ALL) / 2 + 0.5) * width for x in xs], ys, width, color=COLOURS[name], label=label)
ax.set_xticks(range(1, cmax + 1))
ax.set_xlabel("number of contacts N_c (most subspheres touching at once)")
ax.set_ylabel("probability")
ax.set_title("Fig. 5: number of contacts")
ax.legend()
save(fig, "fig5_contacts")


def distribution(key, scale, xlabel, title, name_out):
    fig, ax = plt.subplots(figsize=(6.5, 4))
    values = {name: [v * scale for v in column(name, key)] for name, _ in ALL}
    present = [v for v in values.values() if v]
    if not present:
        ax.text(0.5, 0.5, "no complete impacts", transform=ax.transAxes, ha="center")
        save(fig, name_out)
        return
    lo = min(min(v) for v in present)
    hi = max(max(v) for v in present)
    bins = [lo + (hi - lo) * k / 40 for k in range(41)] if hi > lo else 40
    for name, label in ALL:
        v = values[name]
        if not v:
            continue
        if name == "sphere":
            ax.axvline(sum(v) / len(v), color=COLOURS[name], linestyle="--", label="sphere (p = 1)")
            continue
        ax.hist(v, bins=bins, weights=[1 / len(v)] * len(v), histtype="step", color=COLOURS[name], label=label,
                linewidth=2.0 if name == "reference" else 1.2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("probability")
    ax.set_title(title)
    ax.legend()
    save(fig, name_out)


distribution("f_max", 1.0, "maximum contact force F_max (N)", "Fig. 6: maximum contact force", "fig6_fmax")
distribution("t_contact", 1e6, "contact duration T_c (µs)", "Fig. 7: contact duration", "fig7_tc")


# Fig 8: what the wall sees. (a) the contact-radius distributions (the owner radius of the support
# function under the scene's measure, exact: RESULTS_DIR/supports/*.json); (b) simulated F_max
# against the single-contact prediction for the same orientation, per impact.
def support(name):
    with open(os.path.join(OUT, "supports", f"{name}.json")) as f:
        return json.load(f)


fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.4))
supports = {name: support(name) for name, _ in SAMPLES}
radii = [w["radius"] for s in supports.values() for w in s["owners"]]
r_lo, r_hi = min(radii), max(radii)
r_edges = [r_lo + (r_hi - r_lo) * k / 50 for k in range(51)] if r_hi > r_lo else [r_lo - 0.01, r_lo + 0.01]
for name, label in SAMPLES:  # the owners' exact probabilities on common bins
    s = supports[name]
    p = [0.0] * (len(r_edges) - 1)
    for w in s["owners"]:
        b = min(len(p) - 1, max(0, int((w["radius"] - r_edges[0]) / (r_edges[-1] - r_edges[0]) * len(p))))
        p[b] += w["probability"]
    ax1.stairs(p, r_edges, color=COLOURS[name], label=f"{label}: {s['hull_subspheres']} owners",
               linewidth=2.0 if name == "reference" else 1.2)
ax1.set_xlabel("contact radius R_k / R (owner of the support point)")
ax1.set_ylabel("probability per bin (scene's orientation measure)")
ax1.set_title("Fig. 8a: contact-radius distributions")
ax1.legend(fontsize=8)
lo, hi = float("inf"), 0.0
for name, label in SAMPLES:
    with open(os.path.join(OUT, "impacts", name, "impacts.csv")) as f:
        rows = [r for r in csv.DictReader(f) if r["complete"] == "1"][:2000]
    x = [float(r["f_max_single"]) for r in rows]
    y = [float(r["f_max"]) for r in rows]
    lo, hi = min(lo, min(x + y)), max(hi, max(x + y))
    ax2.scatter(x, y, s=3, alpha=0.4, color=COLOURS[name], label=label)
ax2.plot([lo, hi], [lo, hi], color="black", linewidth=0.8, label="simulated = predicted")
ax2.set_xlabel("predicted single-contact F_max (N)")
ax2.set_ylabel("simulated F_max (N)")
ax2.set_title("Fig. 8b: simulated against predicted F_max (above the line: several contacts)", fontsize=9)
ax2.legend(fontsize=8, markerscale=3)
save(fig, "fig8_contact")


# Fig 9 (reproduce --realisations R > 1): the mean F_max and T_c of every realisation against N, one
# dot per realisation (jittered in N so that they do not hide each other), the mean of each N, the
# reference's own realisations at N = 300 and the sphere as a line.
REALISATIONS = os.path.join(OUT, "realisations.json")
if os.path.exists(REALISATIONS):
    with open(REALISATIONS) as f:
        rj = json.load(f)
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
    for ax, q, scale, unit in ((axes[0], "f_max", 1.0, "N"), (axes[1], "t_contact", 1e6, "µs")):
        for s in rj["samples"]:
            m = [v * scale for v in s[q]["means"]]
            xs = [s["n"] * (1 + 0.03 * ((i + 0.5) / len(m) - 0.5)) for i in range(len(m))]
            ax.scatter(xs, m, s=14, color=COLOURS.get(s["name"], "tab:purple"), alpha=0.8,
                       label=f"{s['name']} (N={s['n']}): {len(m)} realisations")
            lo, hi = (v * scale for v in s[q]["mean_ci"])  # Student t over the realisations
            ax.errorbar([s["n"]], [s[q]["mean"] * scale], yerr=[[s[q]["mean"] * scale - lo], [hi - s[q]["mean"] * scale]],
                        color="black", marker="_", markersize=14, capsize=3, linewidth=1)
        if "sphere" in rj:
            ax.axhline(rj["sphere"][q] * scale, color=COLOURS["sphere"], linestyle="--", label="sphere")
        a = rj.get("anova", {}).get(q, {}).get("optimised")
        title = "mean F_max" if q == "f_max" else "mean contact duration T_c"
        if a:
            title += f": η² = {a['eta_squared']:.2f} [{a['eta_squared_ci'][0]:.2f}, {a['eta_squared_ci'][1]:.2f}], p = {a['p_value']:.2g}"
        ax.set_title(title, fontsize=9)
        ax.set_xscale("log")
        ns = sorted({s["n"] for s in rj["samples"]})
        ax.set_xticks(ns, [str(n) for n in ns])
        ax.minorticks_off()
        ax.set_xlabel("N (subspheres, log scale)")
        ax.set_ylabel(f"realisation mean ({unit})")
    axes[0].legend(fontsize=7)
    fig.suptitle("Fig. 9: realisations against N (bars: 95 % CI of the mean over realisations)")
    save(fig, "fig9_realisations")
