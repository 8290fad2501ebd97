// seamgen — learned UV seams and UV atlases for low-poly meshes.
#include <exception>
#include <iostream>

#include "commands.h"
#include "pipeline.h"

int main(int argc, char** argv) {
  CLI::App app{"seamgen: UV seams and atlases for low-poly meshes"};
  app.require_subcommand(1);
  seamgen::cli::Action run;
  seamgen::cli::register_seams(app, run);
  seamgen::cli::register_info(app, run);
  seamgen::cli::register_cut(app, run);
  seamgen::cli::register_batch(app, run);
  seamgen::cli::register_eval(app, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (run) run();
  } catch (const seamgen::cli::ExitStatus& e) {  // finished, but not every item succeeded (batch)
    return e.code;
  } catch (const std::exception& e) {
    std::cerr << "seamgen: error: " << e.what() << '\n';
    return 1;
  } catch (...) {
    std::cerr << "seamgen: error: unknown failure\n";
    return 1;
  }
  return 0;
}
