#!/usr/bin/env python3
"""Puts the results of a `auvtrack reproduce` or `auvtrack suite` run into README.md, untouched
by hand.

    scripts/update_readme_results.py DIR [SECTION]

A reproduce DIR: copies DIR/figures/fig{3,4,5}_*.png, report.md and report.json to docs/results/
(for another SECTION than the default "reproduce-results": docs/results/SECTION/) and replaces
the README text between the markers <!-- SECTION:begin --> and <!-- SECTION:end --> with the
run's command, date, machine and DIR/report.md's tables.

A suite DIR (it has suite.json): the same with suite.json, suite.md and
figures/suite_success.png, the default SECTION "suite-results" (docs/results/suite-results/) and
suite.md's success tables.

    scripts/update_readme_results.py --ablation SECTION DIR [DIR ...]

Several suite DIRs: the guidance-ablation table of scripts/guidance_ablation.py, with each run's
command; their suite.json and suite.md go to docs/results/SECTION/<k>-suite.{json,md}.
"""
import json
import pathlib
import shutil
import sys

DEFAULT_SECTION = "reproduce-results"
SUITE_SECTION = "suite-results"


def replace_section(root: pathlib.Path, section_name: str, body: list) -> int:
    BEGIN, END = f"<!-- {section_name}:begin -->", f"<!-- {section_name}:end -->"
    readme = root / "README.md"
    text = readme.read_text()
    if BEGIN not in text or END not in text:
        print(f"update_readme_results: README.md lacks the markers {BEGIN} ... {END}", file=sys.stderr)
        return 1
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(head + "\n".join([BEGIN, *body, END]) + tail)
    return 0


def suite_section(run: pathlib.Path, root: pathlib.Path, section_name: str) -> int:
    try:
        suite = json.loads((run / "suite.json").read_text())
        suite_md = (run / "suite.md").read_text()
    except (OSError, ValueError) as e:
        print(f"update_readme_results: {run}: not a finished suite directory ({e})", file=sys.stderr)
        return 1
    lines = suite_md.splitlines()
    # The system and mean per-AUV success tables, with their headings.
    start = next(i for i, l in enumerate(lines) if l.startswith("## System success"))
    stop = next(i for i, l in enumerate(lines) if l.startswith("## Collisions"))
    tables = "\n".join(l.replace("## ", "#### ", 1) if l.startswith("## ") else l
                       for l in lines[start:stop]).strip()
    rel_dir = f"docs/results/{section_name}"
    out_dir = root / rel_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in ("suite.json", "suite.md"):
        shutil.copyfile(run / name, out_dir / name)
    figure = []
    source = run / "figures" / "suite_success.png"
    if source.exists():
        shutil.copyfile(source, out_dir / "suite_success.png")
        figure = [f"![System success per task and policy]({rel_dir}/suite_success.png)", ""]
    status = replace_section(root, section_name, [
        f"Produced by `{suite['command']}` on {suite['date']} ({suite['machine']}); "
        f"{suite['eval_episodes']} evaluation episodes per policy and task, evaluation seed "
        f"{suite['eval_seed']}. Mean over seeds x episodes [95% bootstrap CI]; bold: the best of "
        f"a row.",
        "",
        tables,
        "",
        *figure,
    ])
    if status == 0:
        print(f"README.md: suite results of {run} ({len(suite['tasks'])} tasks in {rel_dir}/)")
    return status


def ablation_section(runs, root: pathlib.Path, section_name: str) -> int:
    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
    import guidance_ablation
    try:
        suites = guidance_ablation.read_suites(runs)
    except guidance_ablation.AblationError as e:
        print(f"update_readme_results: {e}", file=sys.stderr)
        return 1
    rel_dir = f"docs/results/{section_name}"
    out_dir = root / rel_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    for k, run in enumerate(runs, 1):
        for name in ("suite.json", "suite.md"):
            shutil.copyfile(pathlib.Path(run) / name, out_dir / f"{k}-{name}")
    first = suites[0]
    body = [f"From {len(suites)} `auvtrack suite` run{'s' if len(suites) > 1 else ''} "
            f"({first['eval_episodes']} evaluation episodes per policy and task, evaluation seed "
            f"{first['eval_seed']}; mean [95% bootstrap CI over seeds and episodes]); "
            f"\"with\" is the learner, \"without\" its `-no-guidance` variant:", ""]
    body += [f"{k}. `{s['command']}` on {s['date']} ({s['machine']}); {rel_dir}/{k}-suite.md"
             for k, s in enumerate(suites, 1)]
    body += ["", guidance_ablation.ablation_markdown(suites), ""]
    status = replace_section(root, section_name, body)
    if status == 0:
        print(f"README.md: guidance ablation of {len(suites)} suite runs ({rel_dir}/)")
    return status


def main() -> int:
    if len(sys.argv) >= 4 and sys.argv[1] == "--ablation":
        root = pathlib.Path(__file__).resolve().parent.parent
        if not sys.argv[2].replace("-", "").isalnum():
            print(f"update_readme_results: SECTION must be letters, digits and '-' (got {sys.argv[2]!r})",
                  file=sys.stderr)
            return 2
        return ablation_section(sys.argv[3:], root, sys.argv[2])
    if len(sys.argv) not in (2, 3):
        print(__doc__, file=sys.stderr)
        return 2
    run = pathlib.Path(sys.argv[1])
    is_suite = (run / "suite.json").exists()
    section_name = sys.argv[2] if len(sys.argv) == 3 else (SUITE_SECTION if is_suite else DEFAULT_SECTION)
    if not section_name.replace("-", "").isalnum():
        print(f"update_readme_results: SECTION must be letters, digits and '-' (got {section_name!r})",
              file=sys.stderr)
        return 2
    BEGIN, END = f"<!-- {section_name}:begin -->", f"<!-- {section_name}:end -->"
    root = pathlib.Path(__file__).resolve().parent.parent
    if is_suite:
        return suite_section(run, root, section_name)
    try:
        report = json.loads((run / "report.json").read_text())
        report_md = (run / "report.md").read_text()
    except (OSError, ValueError) as e:
        print(f"update_readme_results: {run}: not a finished reproduce directory ({e})", file=sys.stderr)
        return 1
    readme = root / "README.md"
    text = readme.read_text()
    if BEGIN not in text or END not in text:
        print(f"update_readme_results: README.md lacks the markers {BEGIN} ... {END}", file=sys.stderr)
        return 1
    # The tables: from the first table line up to the training-runs section.
    lines = report_md.splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("| algorithm"))
    stop = next((i for i, l in enumerate(lines) if l.startswith("## Training runs")), len(lines))
    tables = "\n".join(lines[start:stop]).strip()
    rel_dir = "docs/results" if section_name == DEFAULT_SECTION else f"docs/results/{section_name}"
    out_dir = root / rel_dir
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in ("report.json", "report.md"):  # provenance, beside the images
        shutil.copyfile(run / name, out_dir / name)
    figures = []
    for name, caption in [("fig3_trajectory", f"Fig. 3: one evaluation episode ({report.get('figure3_policy', '')})"),
                          ("fig4_curves", "Fig. 4: training curves (episode return, mean and 95% CI over seeds)"),
                          ("fig5_success", "Fig. 5: success rates with 95% CIs")]:
        source = run / "figures" / f"{name}.png"
        if source.exists():
            shutil.copyfile(source, out_dir / f"{name}.png")
            figures.append(f"![{caption}]({rel_dir}/{name}.png)")
    section = "\n".join([
        BEGIN,
        f"Produced by `{report['command']}` on {report['date']} ({report['machine']}); "
        f"budget `{report['budget']}`, training config `{report['config']}`, "
        f"{report['eval_episodes']} evaluation episodes per policy, evaluation seed "
        f"{report['eval_seed']}. {report['statistics'][0].upper() + report['statistics'][1:]}.",
        "",
        tables,
        "",
        *[f + "\n" for f in figures],
        END,
    ])
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(head + section + tail)
    print(f"README.md: results of {run} ({len(figures)} figures in {rel_dir}/)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
