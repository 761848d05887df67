#pragma once
/// @file subcommand.hpp
/// The subcommands of fusion_server (see common/app subcommands.hpp): each lives in
/// app/cmd_<name>.cpp and registers itself with `add_<name>_command`.

#include "cooptraj/app/subcommands.hpp"

namespace cooptraj::fusion {

using app::SubcommandAction;
using app::SubcommandFactory;

}  // namespace cooptraj::fusion
