// The printing helpers the subcommands share (study/cmd_list.cpp, study/cmd_explain.cpp), declared
// without CLI11 so that code outside the command line (the env protocol's listing) can use them.
#pragma once
#include <iosfwd>
#include <string>

#include "components/registry.hpp"
#include "core/params.hpp"
#include "envs/registry.hpp"
#include "study/manifest.hpp"

namespace erts::cli {

// Printing helpers shared by the subcommands (study/cmd_list.cpp).
void print_schema_table(const Schema& schema, std::ostream& out, const std::string& indent);
void print_component_list(const ComponentRegistry& reg, std::ostream& out);
// docs/components.md: every component and env as Markdown (`erts list --format markdown`).
void print_components_markdown(const ComponentRegistry& reg, const envs::EnvRegistry& envs,
                               std::ostream& out);
void print_explain(const study::LoadedStudy& loaded, std::ostream& out);  // study/cmd_explain.cpp

}  // namespace erts::cli
