// spt: semi-procedural textures with PPTBF structures, on Vulkan compute.
#include <cstdio>
#include <exception>

#include "app/spt/cli_common.h"
#include "app/spt/commands.h"
#include "engine/io/atomic_file.h"
#include "engine/pptbf/params.h"
#include "engine/vk/check.h"
#ifdef SPT_WITH_VIEWER
#include "app/viewer/view_command.h"
#endif

int main(int argc, char** argv) {
  using namespace spt::cli;
  CLI::App app{"spt - semi-procedural textures: PPTBF structures filled with exemplar details (Vulkan compute)"};
  app.set_version_flag("--version", "spt 0.1.0");
  app.require_subcommand(1);
  Globals globals;
  app.add_option("--device", globals.device,
                 "Vulkan device: cpu (lavapipe), gpu, or a name substring (default: best; env SPT_DEVICE)");
  app.add_flag("--validation", globals.validation, "Enable the Vulkan validation layer (env SPT_VALIDATION=1)");
  app.add_flag("-q,--quiet", globals.quiet, "No progress output");
  addRenderCommand(app, globals);
  addMorphCommand(app, globals);
  addPresetsCommand(app, globals);
  addStructureCommand(app, globals);
  addSynthCommand(app, globals);
  addBenchCommand(app, globals);
  addDbCommand(app, globals);
  addEstimateCommand(app, globals);
#ifdef SPT_WITH_VIEWER
  addViewCommand(app, globals);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "spt: error: %s (see --help)\n", e.what());
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "spt: error: %s\n", e.what());
    return 2;
  } catch (const spt::pptbf::ParamsError& e) {
    std::fprintf(stderr, "spt: error: %s\n", e.what());
    return 2;
  } catch (const spt::io::IoError& e) {
    std::fprintf(stderr, "spt: error: %s\n", e.what());
    return 2;
  } catch (const spt::vk::VulkanError& e) {
    std::fprintf(stderr, "spt: Vulkan error: %s\n", e.what());
    return 1;
  } catch (const std::invalid_argument& e) {  // ParamsError and other input validation
    std::fprintf(stderr, "spt: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spt: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
