#!/usr/bin/env python3
"""Puts the results of a `auvtrack reproduce` run into README.md, untouched by hand.

    scripts/update_readme_results.py DIR

Copies DIR/figures/fig{3,4,5}_*.png, report.md and report.json to docs/results/ and replaces the README text between the
markers <!-- reproduce-results:begin --> and <!-- reproduce-results:end --> with the run's
command, date, machine and DIR/report.md's tables.
"""
import json
import pathlib
import shutil
import sys

BEGIN, END = "<!-- reproduce-results:begin -->", "<!-- reproduce-results:end -->"


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run = pathlib.Path(sys.argv[1])
    root = pathlib.Path(__file__).resolve().parent.parent
    try:
        report = json.loads((run / "report.json").read_text())
        report_md = (run / "report.md").read_text()
    except (OSError, ValueError) as e:
        print(f"update_readme_results: {run}: not a finished reproduce directory ({e})", file=sys.stderr)
        return 1
    # The tables: from the first table line up to the training-runs section.
    lines = report_md.splitlines()
    start = next(i for i, l in enumerate(lines) if l.startswith("| algorithm"))
    stop = next((i for i, l in enumerate(lines) if l.startswith("## Training runs")), len(lines))
    tables = "\n".join(lines[start:stop]).strip()
    out_dir = root / "docs" / "results"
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
            figures.append(f"![{caption}](docs/results/{name}.png)")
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
    readme = root / "README.md"
    text = readme.read_text()
    if BEGIN not in text or END not in text:
        print(f"update_readme_results: README.md lacks the markers {BEGIN} ... {END}", file=sys.stderr)
        return 1
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(head + section + tail)
    print(f"README.md: results of {run} ({len(figures)} figures in docs/results/)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
