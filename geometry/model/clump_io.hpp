// Readers for clumps written by other tools: plain `x y z r` text, CSV, Yade's textClumps (several
// clumps by id), LIGGGHTS particletemplate/multisphere sphere files and LAMMPS molecule files,
// beside qsphere's own particle JSON. Lengths in the file's unit; each clump is moved so that O is
// its bounding box's centre (the shift is recorded). Thread-safety: pure functions.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "geometry/model/particle_io.hpp"

namespace qsphere {

enum class InputFormat { Particle, Xyzr, Csv, YadeClumps, Liggghts, LammpsMolecule };

/// The format's name on the command line: particle, xyzr, csv, yade, liggghts, lammps.
const char* to_string(InputFormat f);
/// The format named `name`; InputError naming `source` and the names otherwise.
InputFormat parse_input_format(const std::string& name, const std::string& source = "--input-format");
/// The format of `path`: `given` when set, else by the extension (.json particle, .xyzr and .txt
/// xyzr, .csv csv, .mol and .molecule lammps); InputError naming the file for any other.
InputFormat input_format_of(const std::string& path, std::optional<InputFormat> given);

/// The format of a file whose text is `text`: `given` when set; else what the content shows where
/// it shows one (a JSON object: particle; a "#format" first line: yade textClumps; an "N atoms"
/// header line: lammps), whatever the extension; else by the extension (input_format_of), and x y
/// z r text for no or an unknown extension.
InputFormat detect_input_format(const std::string& path, const std::string& text, std::optional<InputFormat> given);

/// One clump of a file. `id` is Yade's clump id ("" for single-clump formats). The particle's
/// O is the centre of the clump's bounding box, R its outer reach from there; meta records the
/// source, format, id and `file_origin` (where O lies in the file's frame: file = particle +
/// file_origin). A qsphere particle file is taken as it is (file_origin 0).
struct ClumpRecord {
  std::string id;
  ParticleFile file;
  Eigen::Vector3d file_origin = Eigen::Vector3d::Zero();
};

/// Where O lies in the frame of the file the clump came from: meta "file_origin" (written by the
/// readers of other tools' formats, and kept in a qsphere particle file saved from one), else 0.
/// Outputs add it back, so they stay in that file's frame.
Eigen::Vector3d file_origin(const ParticleFile& f);

/// Parses `text` (named `source` in errors) as `format`. Errors are InputErrors naming the
/// source, the line ("line 7") and the rule: wrong column counts, numbers that do not parse or
/// are not finite, radii ≤ 0, an empty file, unknown CSV columns or LAMMPS keywords and sections,
/// a Yade clump id that reappears after another clump.
std::vector<ClumpRecord> parse_clumps(const std::string& text, const std::string& source, InputFormat format);

/// Reads `path` in `format` (see input_format_of).
std::vector<ClumpRecord> read_clumps(const std::string& path, InputFormat format);

/// The one clump of `path`; with several (a Yade file), the one whose id is `id`. InputError
/// naming the file when it holds several and no id is given, or none has that id.
ClumpRecord read_clump(const std::string& path, InputFormat format, const std::string& id = "");

/// Every clump of `path`, in `given` format or the one detect_input_format finds. A file that
/// does not parse in that format but does in another is refused with the error and the format
/// that reads it ("... (the file reads as yade: --input-format yade)").
std::vector<ClumpRecord> read_any_clumps(const std::string& path, std::optional<InputFormat> given = std::nullopt);

/// The one clump of `path` (read_any_clumps; `id` as read_clump): what every command that takes
/// a particle reads, so each takes every clump format.
ClumpRecord read_any_clump(const std::string& path, std::optional<InputFormat> given = std::nullopt, const std::string& id = "");

}  // namespace qsphere
