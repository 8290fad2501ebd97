// `seamgen info WEIGHTS`: the metadata and tensor table of a weights file,
// without loading tensor data.
#include <iostream>
#include <memory>

#include "commands.h"
#include "seamgen/seamgen_io.h"

namespace seamgen::cli {

void register_info(CLI::App& root, Action& run) {
  struct Args {
    std::string path;
    bool verify = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("info", "Print a weights file's metadata and tensor table");
  cmd->add_option("weights", a->path, "Weights file (.sgw)")->required();
  cmd->add_flag("--verify", a->verify, "Also read all tensor data and verify the checksum");
  cmd->callback([a, &run] {
    run = [a] {
      std::string text;
      throw_if_failed(api::describe_weights(a->path, a->verify, &text));
      std::cout << text;
    };
  });
}

}  // namespace seamgen::cli
