#pragma once
// The help text of `unidyn bench`, shared by the `unidyn` tool (which answers `unidyn bench --help` itself) and
// the benchmark runner `unidyn-bench` that `unidyn bench` runs (bench_runner.cpp).

namespace unidyn::cli {

inline constexpr char kBenchUsage[] =
    "usage: unidyn bench [MODEL ...] [--base MODE] [--algorithms LIST | --schur] [--no-pinocchio]\n"
    "                    [--min-time SECONDS] [--repetitions N] [--states N] [--json]\n"
    "\n"
    "Times forward dynamics (ABA), inverse dynamics (RNEA) and the generalized inertia (CRBA) with Google\n"
    "Benchmark, and Pinocchio's on the identical model in the same run when this build has Pinocchio.\n"
    "With --schur: the Schur-complement solve of the reduced model instead (below), by default on the space\n"
    "robots with 1 to 8 arms (7 to 56 active DoFs).\n"
    "\n"
    "MODEL is a URDF file or a built-in model: space_robot_1arm, space_robot_2arms, ... space_robot_8arms\n"
    "(or space1 ... space8), and example-robot-data's panda, baxter, talos (reduced), ur5 (found through\n"
    "UNIDYN_ROBOTS_DIR or the Pinocchio prefix the build was configured with). Without MODEL: the standard set\n"
    "(Panda fixed; the space robots with 1, 2, 4, 8 arms, Baxter and Talos free-floating).\n"
    "\n"
    "options:\n"
    "  --base MODE          fixed, free-floating, free-flying, flexible or mobile, for every model (default:\n"
    "                       free-floating for the space robots and, in the standard set, Baxter and Talos;\n"
    "                       fixed otherwise)\n"
    "  --algorithms LIST    comma-separated, from aba, rnea, crba and the Schur-complement ones (default:\n"
    "                       aba,rnea,crba):\n"
    "                         schur           form the reduced inertia M = Ma - Map^T Mp^-1 Map by the recursive\n"
    "                                         path [Pinocchio: its CRBA plus the same 6 x 6 Schur complement]\n"
    "                         schur_explicit  form M by the paper's dense operator products (the reference)\n"
    "                         fd_reduced      forward dynamics by the reduced M and Cholesky [Pinocchio: CRBA,\n"
    "                                         nonlinear effects, the same reduction]\n"
    "                         fd_crba         forward dynamics by the full (6 + d) inertia and Cholesky\n"
    "                                         [Pinocchio: CRBA, nonlinear effects, its sparse Cholesky]\n"
    "                         gjac            the generalized Jacobians J = Jq - Jb JD of every end-effector\n"
    "                                         [Pinocchio: computeJointJacobians]\n"
    "  --schur              the Schur-complement set: schur, schur_explicit, fd_reduced, fd_crba, aba, gjac\n"
    "  --no-pinocchio       time unidyn only\n"
    "  --min-time SECONDS   minimum time per repetition (default 0.1)\n"
    "  --repetitions N      repetitions; the table reports their median (default 3)\n"
    "  --states N           random states cycled through (default 100)\n"
    "  --json               print one JSON object instead of the table\n"
    "  --version            print the runner's version and the compiler flags it was built with\n"
    "\n"
    "Columns: median CPU time per call (ns), per degree of freedom, Pinocchio's (the faster of its LOCAL and WORLD\n"
    "conventions for ABA and CRBA), the ratio unidyn / Pinocchio, heap allocations per call, and the bytes held by\n"
    "unidyn's Data. The machine's load shows in the times; the ratios, measured side by side, are steadier.\n"
    "\n"
    "The timing runs in a program of its own, unidyn-bench (beside unidyn, or in libexec/unidyn/ when installed),\n"
    "compiled for the CPU of the machine that built it (-O3 -march=native), while unidyn itself is built for any\n"
    "CPU of its architecture. The table, the JSON and --version name the runner's compiler flags.\n";

}  // namespace unidyn::cli
