#!/usr/bin/env python3
"""The README's result tables and docs/results.md, generated from the runs' own reports.

    scripts/update_readme_results.py import reproduce DIR [--commit REV]  # a reproduce run
    scripts/update_readme_results.py import suite NAME DIR [--commit REV] # a suite run
    scripts/update_readme_results.py import ablation NAME DIR...          # the ablation's suites
    scripts/update_readme_results.py render [--check]

`import` copies a run's report (report.json/.md and Fig. 3-5, or suite.json/.md and the suite
figure) into docs/results/ (a reproduce run: docs/results/; a suite: docs/results/NAME/; an
ablation: docs/results/NAME/<k>-suite.*), with its provenance made readable: the output folder
as a relative name, the machine in words (no kernel build string). A report records the commit
of the build that made it; `--commit REV` names it for a report made by a build that did not
record it (REV must be a commit of this repository). Then it renders.

`render` writes, from those copies alone, the README's sections between <!-- NAME:begin --> and
<!-- NAME:end --> (reproduce-results: the paper experiment; suite-results: the suite's system
success per task and policy, without intervals) and docs/results.md (every table with its
intervals, the figures, the guidance ablation). `--check` writes nothing and exits 1 when
README.md or docs/results.md differ from what the copies give (tests/cli/results_docs_test.sh).
"""
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys

# The checkout (AUVTRACK_RESULTS_ROOT: another tree with README.md and docs/, for tests).
ROOT = pathlib.Path(os.environ.get("AUVTRACK_RESULTS_ROOT") or
                    pathlib.Path(__file__).resolve().parent.parent)
RESULTS = "docs/results"
# The suite runs the README and docs/results.md show, by their folder under docs/results/.
SUITE_CLASSICAL = "suite-results"  # the classical controllers on every task
SUITE_LEARNERS = "suite-learners"  # every learner and classical controller on every task
SUITE_FIVE_SEEDS = "suite-five-seeds"  # five training seeds, with the aggregates over tasks
SUITE_LEARNERS_RANDOM = "suite-learners-random"  # every policy on the distribution tasks
SUITE_PLANNERS_RANDOM = "suite-planners-random"  # its classical and planning runs' own report
# The suite figures an import copies when the run drew them.
SUITE_FIGURES = ("suite_success", "performance_profile", "sample_efficiency")
ABLATION = "suite-ablation"        # the guidance ablation's suite runs


class ResultsError(Exception):
    pass


# ---------------------------------------------------------------------------------------------
# provenance

def relative_out(command: str) -> str:
    """`--out /abs/path/name` -> `--out name`: the folder as the reader would name it."""
    return re.sub(r"--out (/\S*)", lambda m: "--out " + pathlib.PurePath(m.group(1)).name, command)


def machine_in_words(machine: str) -> str:
    """Drops the kernel build string ("..., Linux 6.1.0-...") older reports recorded."""
    return re.sub(r", (Linux|Darwin) \S+$", "", machine)


def clean_report(report: dict, commit: str = None) -> dict:
    report = dict(report)
    if commit:
        report["commit"] = commit
    report["command"] = relative_out(report["command"])
    report["machine"] = machine_in_words(report["machine"])
    if "out" in report:
        report["out"] = pathlib.PurePath(report["out"]).name
    return report


def clean_markdown(text: str, report: dict, cleaned: dict) -> str:
    text = text.replace(report["command"], cleaned["command"])
    return text.replace(report["machine"], cleaned["machine"])


def provenance(report: dict) -> str:
    commit = f", commit {report['commit']}" if report.get("commit") else ""
    return f"`{report['command']}` on {report['date']} ({report['machine']}{commit})"


def read_json(path: pathlib.Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as e:
        raise ResultsError(f"{path}: cannot be read as JSON ({e})")


def copy_file(source: pathlib.Path, target: pathlib.Path):
    if source.resolve() != target.resolve():
        shutil.copyfile(source, target)


def write_clean_report(out: pathlib.Path, target_stem: str, report: dict, md: str,
                       commit: str = None):
    """Writes OUT/target_stem.json and .md with clean provenance."""
    cleaned = clean_report(report, commit)
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{target_stem}.json").write_text(json.dumps(cleaned, indent=2) + "\n")
    (out / f"{target_stem}.md").write_text(clean_markdown(md, report, cleaned))


def read_report(run: pathlib.Path, stem: str):
    report = read_json(run / f"{stem}.json")
    try:
        return report, (run / f"{stem}.md").read_text()
    except OSError as e:
        raise ResultsError(f"{run}: no {stem}.md ({e})")


def copy_report(run: pathlib.Path, out: pathlib.Path, stem: str, commit: str = None):
    """Copies RUN/stem.json and stem.md to OUT/ with clean provenance."""
    write_clean_report(out, stem, *read_report(run, stem), commit)


def commit_option(args: list):
    """Removes `--commit REV` from args; REV checked against the repository."""
    if "--commit" not in args:
        return args, None
    k = args.index("--commit")
    if k + 1 >= len(args):
        raise ResultsError("--commit needs a commit")
    rev = args[k + 1]
    found = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", "--verify",
                            "--quiet", rev + "^{commit}"], capture_output=True, text=True)
    if found.returncode != 0:
        raise ResultsError(f"--commit {rev}: not a commit of this repository")
    return args[:k] + args[k + 2:], found.stdout.strip()


def import_run(kind: str, args: list) -> None:
    args, commit = commit_option(args)
    if kind == "reproduce" and len(args) == 1:
        run, out = pathlib.Path(args[0]), ROOT / RESULTS
        copy_report(run, out, "report", commit=commit)
        for name in ("fig3_trajectory", "fig4_curves", "fig5_success"):
            source = run / "figures" / f"{name}.png"
            if source.exists():
                copy_file(source, out / f"{name}.png")
    elif kind == "suite" and len(args) == 2:
        name, run = args[0], pathlib.Path(args[1])
        if not re.fullmatch(r"[a-z0-9-]+", name):
            raise ResultsError(f"NAME must be lower-case letters, digits and '-' (got {name!r})")
        out = ROOT / RESULTS / name
        copy_report(run, out, "suite", commit=commit)
        for figure in SUITE_FIGURES:
            source = run / "figures" / f"{figure}.png"
            if source.exists():
                copy_file(source, out / f"{figure}.png")
    elif kind == "ablation" and len(args) >= 2:
        name, runs = args[0], [pathlib.Path(a) for a in args[1:]]
        if not re.fullmatch(r"[a-z0-9-]+", name):
            raise ResultsError(f"NAME must be lower-case letters, digits and '-' (got {name!r})")
        out = ROOT / RESULTS / name
        reports = [read_report(run, "suite") for run in runs]  # all read before any is replaced
        for old in out.glob("*-suite.*"):
            old.unlink()
        for k, (report, md) in enumerate(reports, 1):
            write_clean_report(out, f"{k}-suite", report, md)
    else:
        raise ResultsError(__doc__)


# ---------------------------------------------------------------------------------------------
# rendering

def mean_per_auv(entry: dict) -> float:
    if "mean_per_auv_success" in entry:
        return entry["mean_per_auv_success"]["mean"]
    means = [a["mean"] for a in entry["per_auv_success"]]
    return sum(means) / len(means)


def fixed(x, digits=3) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def reproduce_readme(report: dict) -> list:
    rows = ["| algorithm | seeds | mean per-AUV success | system success | collisions / episode |",
            "|---|---|---|---|---|"]
    for a in report["algorithms"]:
        seeds = len(a["seeds"]) if isinstance(a["seeds"], list) else a["seeds"]
        rows.append(f"| {a['name']} | {seeds} | {fixed(mean_per_auv(a))} | "
                    f"{fixed(a['system_success']['mean'])} | "
                    f"{fixed(a['collisions_per_episode']['mean'], 2)} |")
    return [f"From {provenance(report)}: {report['eval_episodes']} evaluation episodes per policy "
            f"(seed {report['eval_seed']}), mean over seeds × episodes; intervals, per-AUV "
            f"figures and plots: [docs/results.md](docs/results.md#the-paper-experiment).", "",
            *rows]


def suite_readme(suite: dict) -> list:
    # The last actors (the headline's); the best evaluated actors are in docs/results.md.
    policies = [p for p in suite["algorithms"] if "@" not in p]
    rows = ["| task | " + " | ".join(policies) + " |", "|---|" + "---|" * len(policies)]
    for task in suite["tasks"]:
        by_name = {a["name"]: a for a in task["algorithms"]}
        means = [by_name[p]["system_success"]["mean"] if p in by_name else None for p in policies]
        # The best as shown: every cell that rounds to the row's best is bold.
        best = max((fixed(m) for m in means if m is not None), default=None)
        cells = [("**" + fixed(m) + "**") if m is not None and fixed(m) == best else fixed(m)
                 for m in means]
        rows.append(f"| {task['name']} | " + " | ".join(cells) + " |")
    seeds = suite["seeds"]
    return [f"System success per task and policy (bold: the best of a row) from "
            f"{provenance(suite)}: {seeds} training seed{'s' if seeds > 1 else ''} per learner, "
            f"{suite['eval_episodes']} evaluation episodes (seed {suite['eval_seed']}); "
            f"intervals, per-AUV success and the best evaluated actors: "
            f"[docs/results.md](docs/results.md#every-policy-on-the-distribution-tasks).", "",
            *rows]


def section_of(md: str, start: str, stop: str = None) -> str:
    lines = md.splitlines()
    try:
        a = next(i for i, l in enumerate(lines) if l.startswith(start))
    except StopIteration:
        raise ResultsError(f"a report lacks the section starting '{start}'")
    b = next((i for i, l in enumerate(lines) if i > a and stop and l.startswith(stop)), len(lines))
    return "\n".join(lines[a:b]).strip()


def demote(md: str, levels: int = 2) -> str:
    return "\n".join(("#" * levels + l) if l.startswith("#") else l for l in md.splitlines())


def read_suite(folder: pathlib.Path):
    """The suite report kept in `folder` (its JSON and Markdown), or None when absent."""
    if not (folder / "suite.json").exists():
        return None
    return read_json(folder / "suite.json"), (folder / "suite.md").read_text()


def figure_lines(folder: str, curves: str) -> list:
    """The performance-profile and sample-efficiency figures a suite import copied to `folder`;
    `curves` ends the caption of the second ("... evaluated during <curves>")."""
    lines = []
    for figure, caption in [("performance_profile", "Performance profiles of the normalised "
                                                    "scores"),
                            ("sample_efficiency",
                             f"Mean per-AUV success evaluated during {curves}")]:
        if (ROOT / RESULTS / folder / f"{figure}.png").exists():
            lines += [f"![{caption}](results/{folder}/{figure}.png)", ""]
    return lines


def results_page() -> str:
    results = ROOT / RESULTS
    report = read_json(results / "report.json")
    report_md = (results / "report.md").read_text()
    parts = ["# Results",
             "",
             "Generated by `scripts/update_readme_results.py render` from the runs' reports kept "
             "in this folder's `results/` (their JSON and Markdown, provenance made readable); a "
             "test keeps this page and the README's tables equal to what those reports give.",
             "",
             "## The paper experiment",
             "",
             f"`scripts/main.sh`: {provenance(report)}; budget `{report['budget']}`, training "
             f"config `{report['config']}`, {report['eval_episodes']} evaluation episodes per "
             f"policy, evaluation seed {report['eval_seed']}. "
             f"{report['statistics'][0].upper() + report['statistics'][1:]}. The whole report: "
             f"[results/report.md](results/report.md).",
             "",
             section_of(report_md, "| algorithm", "## Training runs"),
             ""]
    for name, caption in [("fig3_trajectory", f"Fig. 3: one evaluation episode "
                                              f"({report.get('figure3_policy', '')})"),
                          ("fig4_curves", "Fig. 4: training curves (episode return, mean and 95% "
                                          "CI over seeds)"),
                          ("fig5_success", "Fig. 5: success rates with 95% CIs")]:
        if (results / f"{name}.png").exists():
            parts += [f"![{caption}](results/{name}.png)", ""]
    if found := read_suite(results / SUITE_LEARNERS_RANDOM):
        suite, suite_md = found
        parts += ["## Every policy on the distribution tasks", "",
                  f"{provenance(suite)}; {suite['seeds']} training seed(s) per learner, "
                  f"{suite['eval_episodes']} held-out test instances per policy and task "
                  f"(evaluation seed {suite['eval_seed']}); docs/suite.md and docs/control.md "
                  f"read them. The whole report: [results/{SUITE_LEARNERS_RANDOM}/suite.md]"
                  f"(results/{SUITE_LEARNERS_RANDOM}/suite.md). The classical and planning "
                  f"runs are those of the planners' suite, "
                  f"[results/{SUITE_PLANNERS_RANDOM}/suite.md]"
                  f"(results/{SUITE_PLANNERS_RANDOM}/suite.md) (same plan and evaluation seed).",
                  "",
                  demote(section_of(suite_md, "## System success", "## Collisions"), 1), ""]
        for heading, stop in [("## System success, normalised", "## Generalization gap"),
                              ("## Generalization gap", "## Aggregates over tasks"),
                              ("## Aggregates over tasks", "## Tasks")]:
            if heading in suite_md:
                parts += [demote(section_of(suite_md, heading, stop), 1), ""]
        parts += figure_lines(SUITE_LEARNERS_RANDOM, "training (training instances)")
    parts += ["## The suite on the fixed instances", ""]
    for folder, title in [(SUITE_LEARNERS, "Every policy on the fixed instances"),
                          (SUITE_CLASSICAL, "The classical controllers")]:
        suite = read_json(results / folder / "suite.json")
        suite_md = (results / folder / "suite.md").read_text()
        parts += [f"### {title}", "",
                  f"{provenance(suite)}; {suite['eval_episodes']} evaluation episodes per policy "
                  f"and task, evaluation seed {suite['eval_seed']}, {suite['seeds']} training "
                  f"seed(s) per learner. Mean over seeds × episodes [95% bootstrap CI]; bold: the "
                  f"best of a row. The whole report: [results/{folder}/suite.md]"
                  f"(results/{folder}/suite.md).", "",
                  demote(section_of(suite_md, "## System success", "## Collisions")), ""]
        if "## System success, normalised" in suite_md:
            # Between straight (0) and mpc-oracle (1), where the suite evaluated both.
            parts += [demote(section_of(suite_md, "## System success, normalised", "## Tasks")),
                      ""]
        if (results / folder / "suite_success.png").exists():
            parts += [f"![System success per task and policy](results/{folder}/suite_success.png)",
                      ""]
    five = results / SUITE_FIVE_SEEDS
    if found := read_suite(five):
        suite, suite_md = found
        parts += ["## Five seeds", "",
                  f"{provenance(suite)}; {suite['seeds']} training seeds per learner, "
                  f"{suite['eval_episodes']} evaluation episodes per policy and task (evaluation "
                  f"seed {suite['eval_seed']}); the aggregates are docs/evidence.md's. The whole "
                  f"report: [results/{SUITE_FIVE_SEEDS}/suite.md](results/{SUITE_FIVE_SEEDS}/"
                  f"suite.md).", "",
                  demote(section_of(suite_md, "## System success", "## Collisions")), "",
                  demote(section_of(suite_md, "## Aggregates over tasks", "## Tasks")), ""]
        parts += figure_lines(SUITE_FIVE_SEEDS, "training, mean and 95% CI over seeds")
    ablation = sorted((results / ABLATION).glob("*-suite.json"),
                      key=lambda p: int(p.name.split("-")[0]))
    if ablation:
        sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
        import guidance_ablation
        suites = [read_json(p) for p in ablation]
        parts += ["## The guidance ablation", "",
                  "Every learner with the guidance observation (\"with\") and without it (its "
                  "`-no-guidance` variant, docs/reproduce.md), beside the better classical "
                  "controller of each task, with the one `tuned` recipe and the `quick` budget; "
                  f"from {len(suites)} suite runs:", ""]
        parts += [f"{k}. {provenance(s)}; [results/{ABLATION}/{k}-suite.md]"
                  f"(results/{ABLATION}/{k}-suite.md)" for k, s in enumerate(suites, 1)]
        parts += ["", guidance_ablation.ablation_markdown(suites).strip(), ""]
    return "\n".join(parts).rstrip() + "\n"


def replace_section(text: str, name: str, body: list) -> str:
    begin, end = f"<!-- {name}:begin -->", f"<!-- {name}:end -->"
    if begin not in text or end not in text:
        raise ResultsError(f"README.md lacks the markers {begin} ... {end}")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + "\n".join([begin, *body, end]) + tail


def render(check: bool) -> int:
    results = ROOT / RESULTS
    readme_path, page_path = ROOT / "README.md", ROOT / "docs" / "results.md"
    readme = readme_path.read_text()
    wanted = replace_section(readme, "reproduce-results",
                             reproduce_readme(read_json(results / "report.json")))
    wanted = replace_section(wanted, "suite-results",
                             suite_readme(read_json(results / SUITE_LEARNERS_RANDOM /
                                                    "suite.json")))
    page = results_page()
    if check:
        stale = [p.relative_to(ROOT).as_posix() for p, new in [(readme_path, wanted),
                                                               (page_path, page)]
                 if not p.exists() or p.read_text() != new]
        if stale:
            print(f"update_readme_results: {', '.join(stale)} differ from docs/results/'s reports "
                  f"(run scripts/update_readme_results.py render)", file=sys.stderr)
            return 1
        return 0
    readme_path.write_text(wanted)
    page_path.write_text(page)
    print("README.md and docs/results.md rendered from docs/results/")
    return 0


def main(argv: list) -> int:
    try:
        if len(argv) >= 3 and argv[0] == "import":
            import_run(argv[1], argv[2:])
            return render(False)
        if argv in (["render"], ["render", "--check"]):
            return render(len(argv) == 2)
        print(__doc__, file=sys.stderr)
        return 2
    except ResultsError as e:
        print(f"update_readme_results: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
