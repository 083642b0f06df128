"""Planner speed benchmark (not a test): simulations per second and milliseconds per decision.

    python -m uav4pe_mission_planner.bench [--config conf7.1] [--generative-config uav4pe-energy] [--queries 1000]
                                           [--depth 20] [--json FILE]

Runs, in one process and on the same UAV4PE model and budget (fresh tree per decision, root belief b0 = Landed):
the compiled POMCP (numba), the generic pure-Python POMCP, and pomdp-py 1.3.5.1's POMCP, and prints them side by
side with the ratio. Beside them, at the same budget, the compiled generative POMCP (the kernel that calls a
formulation's numba-jitted step function) on the generative formulation of ``--generative-config`` (the energy
formulation: 13,420 states, 6,710 observations), with random rollouts and with the formulation's own rollout
policy, from its b0. It also reports the numba compile time (cold cache, in a subprocess) and the cost of the
first call in a fresh process with the cache warm, and checks that the tree's memory does not grow across
decisions. pomdp-py is optional: without it the script says how to install it and reports the rest.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from .belief import CategoricalBelief
from .config import ConfigError, load_config
from .pomcp import POMCPPlanner, POMCPSettings

_FIRST_CALL_SNIPPET = """
import time
t0 = time.perf_counter()
from uav4pe_mission_planner import _pomcp_kernel
t1 = time.perf_counter()
_pomcp_kernel.warm_up()
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def _fresh_process_first_call(cache_dir=None):
    """(import seconds, first-call seconds) of the kernel in a new interpreter."""
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", _FIRST_CALL_SNIPPET], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), float(out[1])


def _time_planner(planner, belief, decisions):
    times, queries = [], 0
    for _ in range(decisions):
        start = time.perf_counter()
        _action, info = planner.plan(belief)
        times.append(time.perf_counter() - start)
        queries += info.tree_queries
    return _summary(times, queries)


def _summary(times, queries):
    """sims/s from the median decision (robust to the other processes on a shared machine) and from the mean."""
    decisions = len(times)
    median = statistics.median(times)
    return {"decisions": decisions, "queries": queries, "sims_per_s": queries / decisions / median,
            "sims_per_s_mean": queries / sum(times), "ms_per_decision_median": 1e3 * median,
            "ms_per_decision_mean": 1e3 * sum(times) / decisions}


def _time_generative(config_name, queries, depth, decisions, seed):
    """The compiled generative kernel on a generative formulation, random and formulation rollouts."""
    config = load_config(config_name)
    model = config.model()
    out = {"config": config.name, "states": model.n_states, "observations": model.n_observations,
           "exploration_constant": config.solver.exploration_constant}
    belief = CategoricalBelief(model.initial_belief())
    rollouts = {"random": None}
    if config.formulation.rollout_policy() is not None:
        rollouts["formulation"] = config.formulation.rollout_policy()
    for label, rollout in rollouts.items():
        settings = POMCPSettings(tree_queries=queries, exploration_constant=config.solver.exploration_constant,
                                 max_depth=depth, rollout_policy=rollout)
        planner = POMCPPlanner(model, settings, rng=np.random.default_rng(seed), backend="compiled")
        planner.plan(belief)  # load the kernel before timing
        before = [(id(a), a.nbytes) for a in planner.tree_arrays]
        out[label] = _time_planner(planner, belief, decisions)
        out[label]["tree_memory_constant"] = before == [(id(a), a.nbytes) for a in planner.tree_arrays]
    return out


def run(config_name, queries, depth, compiled_decisions, python_decisions, pomdp_py_decisions, seed, cold,
        generative_config="uav4pe-energy"):
    config = load_config(config_name)
    model = config.model()
    settings = POMCPSettings(tree_queries=queries, exploration_constant=config.solver.exploration_constant,
                             max_depth=depth)
    belief = CategoricalBelief(model.initial_belief())
    results = {"config": config.name, "tree_queries": queries, "max_depth": depth,
               "discount": config.discount, "exploration_constant": settings.exploration_constant}

    if cold:
        with tempfile.TemporaryDirectory() as cache_dir:
            imp, compile_s = _fresh_process_first_call(cache_dir)
        results["numba_compile_cold_cache_s"] = compile_s
    imp, first = _fresh_process_first_call()
    results["fresh_process_import_s"] = imp
    results["fresh_process_first_call_s"] = first

    compiled = POMCPPlanner(model, settings, rng=np.random.default_rng(seed), backend="compiled")
    compiled.plan(belief)  # load the kernel before timing
    before = [(id(a), a.nbytes) for a in compiled.tree_arrays]
    results["compiled"] = _time_planner(compiled, belief, compiled_decisions)
    after = [(id(a), a.nbytes) for a in compiled.tree_arrays]
    results["compiled"]["tree_bytes"] = sum(nbytes for _i, nbytes in after)
    results["compiled"]["tree_memory_constant"] = before == after

    generic = POMCPPlanner(model, settings, rng=np.random.default_rng(seed), backend="python")
    results["python"] = _time_planner(generic, belief, python_decisions)

    if generative_config:
        results["generative"] = _time_generative(generative_config, queries, depth, compiled_decisions, seed)

    try:
        from . import pomdp_py_bridge
        factory = pomdp_py_bridge.TabularAgentFactory(model)
    except ImportError as error:
        results["pomdp_py"] = {"error": str(error)}
    else:
        import pomdp_py
        pomdp_py_bridge.seed_everything(seed)
        particles = pomdp_py_bridge.initial_particles(model, queries, np.random.default_rng(seed))
        times, sims = [], 0
        for _ in range(pomdp_py_decisions):
            result = factory.plan_fresh(particles, queries, depth, settings.exploration_constant)
            times.append(result.planning_time_s)
            sims += result.sims
        results["pomdp_py"] = dict(_summary(times, sims), version=getattr(pomdp_py, "__version__", "1.3.5.1"))
    return results


def report(results) -> str:
    lines = ["UAV4PE POMCP benchmark: %s, %d tree queries, depth %d, discount %g, c %g, fresh tree per decision"
             % (results["config"], results["tree_queries"], results["max_depth"], results["discount"],
                results["exploration_constant"])]
    lines.append("sims/s = queries per decision / median decision time (mean-based figure in parentheses)")
    lines.append("%-30s %10s %11s %16s %10s" % ("solver", "sims/s", "(mean)", "ms/decision(med)", "decisions"))
    rows = [("compiled POMCP (numba)", results["compiled"]), ("generic POMCP (pure Python)", results["python"]),
            ("pomdp-py POMCP", results["pomdp_py"])]
    for label, r in rows:
        if "error" in r:
            lines.append("%-30s %s" % (label, r["error"]))
        else:
            lines.append("%-30s %10.0f %11s %16.3f %10d" % (label, r["sims_per_s"], "(%.0f)" % r["sims_per_s_mean"],
                                                              r["ms_per_decision_median"], r["decisions"]))
    py = results["pomdp_py"]
    if "error" not in py:
        for label, key in (("compiled", "compiled"), ("generic", "python")):
            r = results[key]
            lines.append("ratio %s / pomdp-py: %.1fx sims/s, %.1fx ms/decision"
                         % (label, r["sims_per_s"] / py["sims_per_s"],
                            py["ms_per_decision_median"] / r["ms_per_decision_median"]))
    g = results.get("generative")
    if g:
        lines.append("compiled generative POMCP (numba step) on %s: %d states, %d observations, same budget, c %g, "
                     "root belief b0" % (g["config"], g["states"], g["observations"], g["exploration_constant"]))
        for label in ("random", "formulation"):
            if label in g:
                r = g[label]
                lines.append("%-30s %10.0f %11s %16.3f %10d" % ("  %s rollouts" % label, r["sims_per_s"],
                                                                  "(%.0f)" % r["sims_per_s_mean"],
                                                                  r["ms_per_decision_median"], r["decisions"]))
    c = results["compiled"]
    lines.append("compiled tree: %d bytes preallocated, unchanged across %d decisions: %s"
                 % (c["tree_bytes"], c["decisions"], c["tree_memory_constant"]))
    if "numba_compile_cold_cache_s" in results:
        lines.append("numba compile with a cold cache: %.2f s" % results["numba_compile_cold_cache_s"])
    lines.append("fresh process with a warm cache: import %.2f s, first call %.3f s"
                 % (results["fresh_process_import_s"], results["fresh_process_first_call_s"]))
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m uav4pe_mission_planner.bench", description=__doc__.split("\n")[0])
    parser.add_argument("--config", default="conf7.1", help="configuration name or file (default conf7.1)")
    parser.add_argument("--generative-config", default="uav4pe-energy",
                        help="a compiled generative formulation's configuration for the generative kernel's figures "
                             "(default uav4pe-energy; '' to skip)")
    parser.add_argument("--queries", type=int, default=1000, help="tree queries per decision (default 1000)")
    parser.add_argument("--depth", type=int, default=20, help="max depth, tree + rollout (default 20)")
    parser.add_argument("--decisions", type=int, default=500, help="compiled-path decisions (default 500)")
    parser.add_argument("--python-decisions", type=int, default=10, help="pure-Python decisions (default 10)")
    parser.add_argument("--pomdp-py-decisions", type=int, default=20, help="pomdp-py decisions (default 20)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-cold-compile", action="store_true", help="skip the cold-cache compile measurement")
    parser.add_argument("--json", help="also write the results to this JSON file")
    args = parser.parse_args(argv)
    for name in ("queries", "depth", "decisions", "python_decisions", "pomdp_py_decisions"):
        if getattr(args, name) < 1:
            parser.error("--%s must be >= 1" % name.replace("_", "-"))
    try:
        results = run(args.config, args.queries, args.depth, args.decisions, args.python_decisions,
                      args.pomdp_py_decisions, args.seed, cold=not args.no_cold_compile,
                      generative_config=args.generative_config)
    except ConfigError as error:
        print("error: %s" % error, file=sys.stderr)
        return 1
    print(report(results))
    if "error" in results["pomdp_py"]:
        print("note: %s" % results["pomdp_py"]["error"])
    if args.json:
        tmp = args.json + ".tmp"
        with open(tmp, "w") as handle:
            json.dump(results, handle, indent=2)
        os.replace(tmp, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
