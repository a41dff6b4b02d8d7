#!/usr/bin/env python3
"""The guidance ablation as one Markdown table, from the suite.json of one or more finished
`auvtrack suite` runs.

    scripts/guidance_ablation.py SUITE_DIR [SUITE_DIR ...] > table.md

For every task and every learner L that some run trained as L (with the training config's
guidance observation) or as L-no-guidance (without it), a row gives the system and mean per-AUV
success of both, each "mean [95% CI]" as suite.json holds them, and the best classical
controller of the task (the higher system success of lgvf and lgvf-current). A policy that no
run trained on that task shows "–". When several runs hold the same task and policy, the first
run given wins. Runs should share the evaluation episodes and seed (checked).
"""
import json
import pathlib
import sys

LEARNERS = ("masac", "matd3", "maddpg", "mappo")
CLASSICAL = ("lgvf", "lgvf-current")
SUFFIX = "-no-guidance"


def cell(entry, key):
    if entry is None:
        return "–"
    m = entry[key]
    return f"{m['mean']:.3f} [{m['ci95'][0]:.3f}, {m['ci95'][1]:.3f}]"


class AblationError(Exception):
    pass


def read_suites(dirs):
    """The suite.json of each directory, checked to share the evaluation episodes and seed."""
    suites = []
    for arg in dirs:
        path = pathlib.Path(arg) / "suite.json"
        try:
            suite = json.loads(path.read_text())
        except (OSError, ValueError) as e:
            raise AblationError(f"{path}: not a finished suite ({e})")
        if suites and (suite["eval_episodes"], suite["eval_seed"]) != (
                suites[0]["eval_episodes"], suites[0]["eval_seed"]):
            raise AblationError(
                f"{path}: evaluated on {suite['eval_episodes']} episodes of seed {suite['eval_seed']}, "
                f"not {suites[0]['eval_episodes']} of seed {suites[0]['eval_seed']} like the first run")
        suites.append(suite)
    return suites


def ablation_markdown(suites) -> str:
    policies = {}  # (task, policy) -> algorithm entry; the first run holding it wins
    tasks = []
    for suite in suites:
        for task in suite["tasks"]:
            if task["name"] not in tasks:
                tasks.append(task["name"])
            for entry in task["algorithms"]:
                policies.setdefault((task["name"], entry["name"]), entry)
    lines = ["| task | learner | system, with | system, without | mean per AUV, with | "
             "mean per AUV, without | best classical (system) |",
             "|---|---|---|---|---|---|---|"]
    for task in tasks:
        classical = [(p, policies[(task, p)]) for p in CLASSICAL if (task, p) in policies]
        best = max(classical, key=lambda pe: pe[1]["system_success"]["mean"], default=None)
        best_text = f"{best[0]} {cell(best[1], 'system_success')}" if best else "–"
        for learner in LEARNERS:
            with_ = policies.get((task, learner))
            without = policies.get((task, learner + SUFFIX))
            if with_ is None and without is None:
                continue
            lines.append(f"| {task} | {learner} | {cell(with_, 'system_success')} | "
                         f"{cell(without, 'system_success')} | {cell(with_, 'mean_per_auv_success')} | "
                         f"{cell(without, 'mean_per_auv_success')} | {best_text} |")
    return "\n".join(lines)


def main() -> int:
    if len(sys.argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        print(ablation_markdown(read_suites(sys.argv[1:])))
    except AblationError as e:
        print(f"guidance_ablation: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
