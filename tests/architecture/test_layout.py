"""The layout rules of the project, checked on the source: planning/ has no Systems, no I/O
and no Meshcat; no capability subpackage of systems/ imports another; every subcommand is a
module with `add_arguments` and `run` in `systems.cli.COMMANDS`."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

from systems.paths import REPO

CAPABILITIES = ("pulling", "rearrangement", "contact_modes", "primitives")


def imports_of(path: Path) -> set[str]:
    """Every module `path` imports (absolute names), TYPE_CHECKING blocks excluded."""
    tree = ast.parse(path.read_text())
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            node.body = []  # type-only imports do not load the module
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def sources(folder: str) -> list[Path]:
    return sorted((REPO / folder).rglob("*.py"))


@pytest.mark.parametrize("path", sources("planning"), ids=lambda p: str(p.relative_to(REPO)))
def test_planning_has_no_systems_io_or_meshcat(path: Path):
    banned = ("pydrake.systems", "pydrake.visualization", "systems", "hardware", "yaml",
              "meshcat", "matplotlib")
    bad = [m for m in imports_of(path)
           if any(m == b or m.startswith(b + ".") for b in banned)
           or m == "pydrake.geometry.Meshcat"]
    assert not bad, f"{path.name} imports {bad}"
    source = path.read_text()
    assert "open(" not in source and ".read_text(" not in source, f"{path.name} does file I/O"


@pytest.mark.parametrize("path", sources("systems"), ids=lambda p: str(p.relative_to(REPO)))
def test_no_capability_imports_another(path: Path):
    parts = path.relative_to(REPO / "systems").parts
    if len(parts) < 2:
        return
    own = parts[0]
    for module in imports_of(path):
        for other in CAPABILITIES:
            if other != own and module.startswith(f"systems.{other}"):
                pytest.fail(f"systems/{'/'.join(parts)} imports {module}")


def test_shared_modules_import_no_capability():
    """The top of systems/ (scenario files, run folder, errors, ...) knows no capability;
    only the command table and the `run` command dispatch to them."""
    dispatchers = {"cli.py", "run_command.py"}
    for path in (REPO / "systems").glob("*.py"):
        if path.name in dispatchers:
            continue
        for module in imports_of(path):
            assert not any(module.startswith(f"systems.{c}") for c in CAPABILITIES), (
                f"systems/{path.name} imports {module}")


def test_hardware_knows_no_systems_or_planning():
    for path in sources("hardware"):
        assert not any(m.startswith(("systems", "planning")) for m in imports_of(path)), path


def test_every_capability_has_its_room():
    for capability in CAPABILITIES:
        assert (REPO / "systems" / capability / "__init__.py").is_file()
        assert (REPO / "planning" / capability / "__init__.py").is_file() or (
            capability == "primitives")


def test_every_subcommand_is_one_module_in_the_table():
    from systems.cli import COMMANDS, parser

    for name, module_name in COMMANDS.items():
        module = importlib.import_module(module_name)
        assert callable(module.add_arguments) and callable(module.run), name
        assert module.HELP and module.DESCRIPTION, name
    choices = parser()._subparsers._group_actions[0].choices  # noqa: SLF001
    assert set(choices) == set(COMMANDS)


@pytest.mark.parametrize("argv", [["-v", "modes", "box1", "--json"],
                                  ["modes", "-v", "box1", "--json"],
                                  ["modes", "box1", "--json", "--verbose"]])
def test_global_options_work_anywhere(argv, capsys):
    from systems.cli import main

    assert main(argv) == 0
    assert '"modes": 196' in capsys.readouterr().out
