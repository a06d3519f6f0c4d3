// Every subcommand, for main.cpp to register (one header per command file, tools/cmd_*.hpp).
// Thread-safety: single-threaded CLI.
#pragma once

#include "tools/cmd_generate.hpp"
#include "tools/cmd_rho.hpp"
#include "tools/cmd_profile.hpp"
#include "tools/cmd_geometry.hpp"
#include "tools/cmd_bench.hpp"
#include "tools/cmd_optimize.hpp"
#include "tools/cmd_table1.hpp"
#include "tools/cmd_impact.hpp"
#include "tools/cmd_support.hpp"
#include "tools/cmd_render.hpp"
#include "tools/cmd_reproduce.hpp"
#include "tools/cmd_pareto.hpp"
#include "tools/cmd_compare.hpp"
#include "tools/cmd_fit.hpp"
