"""The user documentation (README.md, docs/) is the user's reference: it must stay inside the
repository, describe the formats the code reads, and quote what the code produces.

- every relative link resolves to a file of the repository, and nothing points outside it;
- docs/cli.md's synopsis of each command names every option the command's parser accepts;
- the annotated scenario example of docs/scenario-format.md is accepted by the loader, and
  every key the loader accepts is documented there;
- every deterministic block written by tools/regenerate_docs.py (the mission's maneuvers and
  closure times, the paper examples' plans, the simulation table, the API example's output)
  equals what the commands print now, to the printed precision.
"""
from __future__ import annotations

import argparse
import fnmatch
import importlib.util
import re
import sys
from pathlib import Path

import pytest
import yaml

from aerograsp import scenario as scenario_module
from aerograsp import simulation_settings
from aerograsp.sweep import spec as spec_module

ROOT = Path(__file__).resolve().parents[3]
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md"] + sorted(DOCS.glob("*.md"))
#: Pages other branches write (flight envelope, ArduPilot, PX4, robustness, transfers, testing);
#: linked already, checked like every other page as soon as they exist.
PENDING_PAGES = {"flight-envelope.md", "flying-ardupilot.md", "flying-px4.md", "robustness.md", "transfers.md",
                 "testing.md"}
LINK = re.compile(r"\]\(([^)\s]+)\)")


def _regenerator():
    spec = importlib.util.spec_from_file_location("regenerate_docs", ROOT / "tools" / "regenerate_docs.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["regenerate_docs"] = module
    spec.loader.exec_module(module)
    return module


def test_the_documented_pages_exist():
    for name in ("index.md", "conventions.md", "scenario-format.md", "files.md", "cli.md", "planning.md",
                 "simulation.md", "missions.md", "replanning.md", "sweeps.md", "benchmarks.md", "erratum.md",
                 "flying.md", "install.md"):
        assert (DOCS / name).is_file(), name


def test_links_stay_inside_the_repository_and_resolve():
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        assert "CONVENTIONS.md" not in text and "/work/" not in text, page.name
        for target in LINK.findall(text):
            if re.match(r"[a-z]+://", target) or target.startswith("#"):
                continue
            path = (page.parent / target.split("#", 1)[0]).resolve()
            assert ROOT in path.parents or path == ROOT, f"{page.name} links outside the repository: {target}"
            if path.name in PENDING_PAGES and not path.exists():
                continue
            assert path.exists(), f"{page.name}: broken link {target}"


def test_readme_fits_on_a_few_screens_and_starts_with_the_two_commands():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 210
    fence = lines.index("```sh")
    assert lines[fence + 1].startswith("tools/run_example.sh") and lines[fence + 2].startswith("tools/test.sh")
    assert any(line.startswith("![") and "docs/img/" in line for line in lines)
    image = re.search(r"\((docs/img/[^)]+\.png)\)", "\n".join(lines)).group(1)
    assert (ROOT / image).is_file() and (ROOT / image).stat().st_size < 200_000


def _scenario_format():
    return (DOCS / "scenario-format.md").read_text(encoding="utf-8")


def test_the_annotated_scenario_example_is_a_valid_scenario():
    example = re.search(r"```yaml\n(.*?)```", _scenario_format(), re.S).group(1)
    data = yaml.safe_load(example)
    parsed = scenario_module.parse_scenario(data)
    # The values shown as defaults are the loader's defaults.
    defaults = scenario_module.PlannerSettings()
    assert parsed.planner.max_evaluations == defaults.max_evaluations == data["planner"]["max_evaluations"]
    assert parsed.planner.sample_rate == defaults.sample_rate == data["planner"]["sample_rate"]
    sim = simulation_settings.SimulationSettings()
    for key in ("physics_rate", "control_rate", "record_rate", "hold_time", "capture_position_tolerance",
                "capture_velocity_tolerance", "seed"):
        assert data["simulation"][key] == getattr(sim, key), key
    for key in simulation_settings.NOISE_KEYS:
        assert data["simulation"]["noise"][key] == getattr(sim.noise, key), key


def test_every_key_the_loader_accepts_is_documented():
    text = _scenario_format()
    keys = (scenario_module._TOP_KEYS + scenario_module._VEHICLE_KEYS + scenario_module._GRIPPER_KEYS
            + scenario_module._STATE_KEYS + scenario_module._TARGET_KEYS + scenario_module._PLANNER_KEYS
            + scenario_module._GUESS_KEYS + scenario_module._TASK_KEYS + simulation_settings.SIMULATION_KEYS
            + simulation_settings.NOISE_KEYS + simulation_settings.GUST_KEYS + simulation_settings.GAIN_KEYS)
    missing = sorted({k for k in keys if not re.search(rf"`(\w+\.)?{k}`|^\s*{k}:", text, re.M)})
    assert not missing, f"scenario keys missing from docs/scenario-format.md: {missing}"
    sweeps = (DOCS / "sweeps.md").read_text(encoding="utf-8")
    missing = sorted(k for k in spec_module.TOP_KEYS + spec_module.AXIS_KEYS if k not in sweeps)
    assert not missing, f"sweep keys missing from docs/sweeps.md: {missing}"


def test_the_regenerator_knows_every_block_and_every_block_has_its_footer():
    regen = _regenerator()
    found = regen.documented_blocks()
    assert {"mission", "sweep", "paper-plans", "simulation-table", "example-01", "main-job"} <= set(found)
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for name, start, end in regen.blocks(text):
            assert name in regen.RECIPES, f"{page.name}: unknown block {name}"
            body, footer = regen.split_block(text[start:end])
            assert body.strip(), f"{page.name}: block {name} is empty: run tools/regenerate_docs.py {name}"
            assert footer.startswith(regen.FOOTER_PREFIX) and "commit" in footer, f"{page.name}: {name} footer"


@pytest.mark.parametrize("name", ["mission", "paper-plans", "example-01", "main-job", "simulation-table"])
def test_documented_outputs_match_what_the_code_produces(name):
    regen = _regenerator()
    assert regen.RECIPES[name].deterministic
    fresh = regen.masked(regen.body_of(name), name)
    places = regen.documented_blocks().get(name, [])
    assert places, f"no block {name} in the docs"
    for page, body in places:
        assert regen.masked(body, name) == fresh, (
            f"{page.relative_to(ROOT)}: block {name!r} is stale; run `python3 tools/regenerate_docs.py {name}`")


def test_the_mission_numbers_are_quoted_to_their_printed_precision():
    """The mission page states the maneuvers and closure times in prose-free table form; check
    them against plan.json read independently of the regenerator's rendering."""
    import json
    import subprocess

    text = (DOCS / "missions.md").read_text(encoding="utf-8")
    rows = re.findall(r"^\| (\d+) \| (grasp|release) \| (\w+) \| ([0-9.]+) \| ([0-9.]+) \|$", text, re.M)
    assert len(rows) == 4
    out = ROOT / "out" / "docs" / "mission_check"
    subprocess.run([sys.executable, "-m", "aerograsp.cli", "plan", "examples/mission_two_pick_place.yaml", "-o",
                    str(out), "-q"], cwd=ROOT, check=True)
    tasks = json.loads((out / "plan.json").read_text())["tasks"]
    for (k, action, maneuver, t_grasp, t_end), task in zip(rows, tasks):
        assert (action, maneuver) == (task["action"], task["maneuver"]), k
        assert abs(float(t_grasp) - task["t_grasp"]) <= 0.005 + 1e-12, k
        assert abs(float(t_end) - task["t_end"]) <= 0.005 + 1e-12, k


def _subcommand_parsers():
    from aerograsp.cli import build_parser

    (commands,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return commands.choices


def test_the_cli_page_names_every_option_of_every_command():
    # The parser is the truth; a synopsis that lags it (as fly's did, 16 options behind) sends
    # users to --help for what the reference page claims to describe.
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    commands = _subcommand_parsers()
    assert {"plan", "simulate", "export", "fly", "sitl", "sweep"} <= set(commands)
    for name, parser in commands.items():
        section = re.search(rf"## `aerograsp {name}`\n\n```\n(.*?)```", text, re.S)
        assert section, f"docs/cli.md has no synopsis for `aerograsp {name}`"
        synopsis = section.group(1)
        for action in parser._actions:
            names = [o for o in action.option_strings if o not in ("-h", "--help")]
            if names:
                assert any(re.search(re.escape(o) + r"(?![\w-])", synopsis) for o in names), \
                    f"`aerograsp {name}`: docs/cli.md's synopsis lacks {names[-1]}"


def test_the_cli_page_groups_fly_options_as_its_help_does():
    # fly has some 60 options; the page's table of groups is how a reader finds one, so each of
    # its rows must be one of the parser's argument groups, naming that group's options.
    text = (DOCS / "cli.md").read_text(encoding="utf-8")
    table = text[text.index("The options in groups, as `aerograsp fly --help` shows them"):]
    rows = re.findall(r"^\| ([^|]+?) \| ([^|]+?) \| [^|]+\|$", table.split("\n\n")[1], re.M)[2:]  # past head, rule
    parser = _subcommand_parsers()["fly"]
    groups = {g.title: g for g in parser._action_groups if g.title not in ("positional arguments", "options")}
    assert [title for title, _ in rows] == list(groups), "docs/cli.md's groups of fly's options"
    for title, cell in rows:
        documented = set(re.findall(r"`(-[\w*-]+)`", cell))  # `--settle-*`, `--*-timeout`: globs
        options = {o for a in groups[title]._group_actions for o in a.option_strings}
        for action in groups[title]._group_actions:
            assert any(fnmatch.fnmatchcase(o, d) for o in action.option_strings for d in documented), \
                f"fly's group {title!r}: the page lacks {action.option_strings[-1]}"
        for d in documented:
            assert any(fnmatch.fnmatchcase(o, d) for o in options), f"docs/cli.md puts {d} in fly's group {title!r}"
