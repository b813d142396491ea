#pragma once
// `gripkit dataset <subcommand>`: the grasp-trial dataset files (docs/datasets.md). cmd_dataset.cpp holds
// the table of subcommands; a subcommand is one row, its setup function may live in another file and be
// declared here.

#include <CLI/CLI.hpp>

namespace gk::tools {

// One row of the `gripkit dataset` table.
struct DatasetCommand {
  const char* name;
  const char* description;
  // Adds the options and the callback to the subcommand the dispatcher created for the row.
  void (*setup)(CLI::App& sub);
};

// `gripkit dataset generate` (dataset_generate.cpp).
void setup_dataset_generate(CLI::App& sub);

}  // namespace gk::tools
