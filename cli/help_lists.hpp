#pragma once
// The lists in the help texts, made from the registries (metrics, optimizers, presets,
// experiment types, mesh file formats) so that a new entry shows up in every help text without
// editing any of them.
#include <string>

namespace hexshape::cli {

// One line per entry, "  name   description", names aligned; a family ("nlopt:") is shown as
// "nlopt:<ALGORITHM>".
std::string metrics_help();
std::string optimizers_help();
std::string presets_help();
// studies_only: every type but "optimize" (what `hexshape levelset` runs).
std::string experiment_types_help(bool studies_only = false);
std::string file_formats_help();

// "\n\n<title>:\n<table>" without the table's last newline, to end a command's description.
std::string help_section(const std::string& title, const std::string& table);

// "a, b, c" for an option's help line.
std::string metric_names_help();
std::string optimizer_names_help();
std::string preset_names_help();
std::string experiment_type_names_help(bool studies_only = false);

}  // namespace hexshape::cli
