// fusion_server: the fusion daemon (DDS in, map-frame trajectory tables out).
//   fusion_server [run] -c FILE [--set k=v]...
// Its offline tools (batch, compare, postprocess, postprocess-eval, eval,
// track-kitti, frenet, map, export, report-data) are served by cooptraj-tools: `fusion_server batch ...`
// runs `cooptraj-tools batch ...`, so the daemon links only what it runs.

#include "cmd_run.hpp"
#include "cooptraj/app/app.hpp"
#include "cooptraj/app/subcommands.hpp"

namespace {

using cooptraj::app::HandedOverCommand;
using cooptraj::app::SubcommandFactory;

constexpr SubcommandFactory kSubcommands[] = {cooptraj::fusion::add_run_command};

constexpr HandedOverCommand kTools[] = {
    {"batch", "cooptraj-tools"},       {"compare", "cooptraj-tools"},
    {"postprocess", "cooptraj-tools"}, {"postprocess-eval", "cooptraj-tools"},
    {"eval", "cooptraj-tools"},        {"track-kitti", "cooptraj-tools"},
    {"frenet", "cooptraj-tools"},      {"map", "cooptraj-tools"},
    {"export", "cooptraj-tools"},      {"report-data", "cooptraj-tools"},
};

}  // namespace

int main(int argc, char** argv) {
  return cooptraj::app::run_main("fusion_server", [&] {
    return cooptraj::app::run_subcommands(argc, argv,
                                          "CoopTraj fusion server: agents over DDS in, map-frame trajectory tables out",
                                          cooptraj::fusion::add_run_options, kSubcommands, kTools);
  });
}
