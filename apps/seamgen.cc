// seamgen — learned UV seams and UV atlases for low-poly meshes.
#include <cstring>
#include <exception>
#include <iostream>

#include "commands.h"
#include "heap.h"
#include "pipeline.h"

namespace {

// Usage errors follow the convention of command-line tools: one line that
// names what is wrong and where help is, exit code 2 (file and data errors
// exit 1).
int usage_error(const CLI::App& app, const CLI::ParseError& e) {
  std::string where = "seamgen";
  for (const CLI::App* sub : app.get_subcommands()) where += " " + sub->get_name();
  std::string msg = e.what();
  for (char& c : msg)
    if (c == '\n') c = ' ';
  std::cerr << "seamgen: error: " << msg << " (see '" << where << " --help')\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string version = std::string("seamgen ") + seamgen::api::version() +
                              " (default model: " + seamgen::api::default_model_name() + ")";
  if (argc == 2 && std::strcmp(argv[1], "--version") == 0) {  // what CLI11 would print, without building it
    std::cout << version << '\n';
    return 0;
  }
  CLI::App app{"seamgen: UV seams and atlases for low-poly meshes"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version);
  seamgen::cli::Action run;
  // `seamgen SUB ...` registers SUB alone (each subcommand's options are a
  // fair part of a small cut's start-up); help, --help and errors see all.
  struct Sub {
    const char* name;
    void (*add)(CLI::App&, seamgen::cli::Action&);
  };
  const Sub subs[] = {{"seams", seamgen::cli::register_seams}, {"info", seamgen::cli::register_info},
                      {"cut", seamgen::cli::register_cut},     {"batch", seamgen::cli::register_batch},
                      {"eval", seamgen::cli::register_eval}};
  const Sub* only = nullptr;
  for (const Sub& sub : subs)
    if (argc > 1 && std::strcmp(argv[1], sub.name) == 0) only = &sub;
  for (const Sub& sub : subs)
    if (!only || only == &sub) sub.add(app, run);
  // `seamgen help [SUBCOMMAND]`, as git and cargo have it.
  std::string help_for;
  CLI::App* help = app.add_subcommand("help", "Print the help of seamgen or of one subcommand");
  help->add_option("subcommand", help_for, "seams, cut, eval, batch or info");
  help->callback([&] {
    if (help_for.empty()) {
      std::cout << app.help();
      return;
    }
    for (CLI::App* sub : app.get_subcommands({}))
      if (sub->get_name() == help_for && sub != help) {
        std::cout << sub->help();
        return;
      }
    throw CLI::ValidationError("help", "no subcommand '" + help_for + "'; the subcommands are seams, cut, "
                                       "eval, batch and info");
  });
  if (argc > 1 && argv[1][0] != '-' && !only) {  // CLI11 would only say "A subcommand is required"
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->get_name() == argv[1];
    if (!known) {
      std::cerr << "seamgen: error: unknown subcommand '" << argv[1]
                << "'; the subcommands are seams, cut, eval, batch, info and help (see 'seamgen --help')\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    return usage_error(app, e);
  }
  try {
    // The work's buffers on huge pages (not for --help or a usage error).
    if (run) seamgen::cli::reserve_huge_page_heap(size_t(64) << 20);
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
