"""The package's import structure: no cycles, every module importable on its own, no side effects."""

from __future__ import annotations

import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import aenav

PACKAGE = Path(aenav.__file__).resolve().parent


def module_names() -> list[str]:
    names = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if "conf" in path.relative_to(PACKAGE).parts:
            continue
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return names


def imported_aenav_modules(name: str, known: set[str]) -> set[str]:
    """Every aenav module ``name`` imports, at the top or inside a function."""
    path = PACKAGE.parent / Path(*name.split("."))
    path = path / "__init__.py" if path.is_dir() else path.with_suffix(".py")
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("aenav"):
            for alias in node.names:
                full = f"{node.module}.{alias.name}"
                found.add(full if full in known else node.module)
        elif isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names if alias.name.startswith("aenav")}
    return {m for m in found if m in known and m != name}


def test_module_graph_has_no_cycle():
    """Imports inside functions included: a cycle hidden that way is still a cycle."""
    known = set(module_names())
    graph = {name: imported_aenav_modules(name, known) for name in known}
    # A package's __init__ re-exporting its modules is not a cycle of the modules themselves.
    graph = {name: {m for m in deps if not name.startswith(m + ".")} for name, deps in graph.items()}
    state: dict[str, int] = {}

    def visit(node: str, trail: list[str]) -> None:
        state[node] = 1
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                raise AssertionError("import cycle: " + " -> ".join([*trail[trail.index(dep) :], dep]))
            if dep not in state:
                visit(dep, [*trail, dep])
        state[node] = 2

    for name in sorted(graph):
        if name not in state:
            visit(name, [name])


def test_every_module_imports_alone_without_side_effects():
    """Each module in a fresh set of aenav modules (third-party packages loaded once, for speed):
    it imports, and importing it registers no Hydra config and changes no matplotlib backend."""
    script = textwrap.dedent(
        f"""
        import importlib, sys
        import matplotlib, torch, torchrl, tensordict, hydra
        from hydra.core.config_store import ConfigStore
        backend = matplotlib.get_backend()
        failures = []
        for name in {module_names()!r}:
            for loaded in [m for m in sys.modules if m == "aenav" or m.startswith("aenav.")]:
                del sys.modules[loaded]
            before = {{k: set(v) if isinstance(v, dict) else v for k, v in ConfigStore.instance().repo.items()}}
            try:
                importlib.import_module(name)
            except Exception as err:
                failures.append(f"{{name}}: {{type(err).__name__}}: {{err}}")
                continue
            after = {{k: set(v) if isinstance(v, dict) else v for k, v in ConfigStore.instance().repo.items()}}
            if after != before:
                failures.append(f"{{name}}: registers Hydra configs at import")
            if matplotlib.get_backend() != backend:
                failures.append(f"{{name}}: switches the matplotlib backend at import")
        print("\\n".join(failures))
        sys.exit(1 if failures else 0)
        """
    )
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr


def test_agents_know_nothing_of_the_env_side():
    """The task the agent learns (its action, its reward) is configured on the env side, not in ``agents``."""
    known = set(module_names())
    for name in (m for m in known if m.startswith("aenav.agents")):
        assert not {m for m in imported_aenav_modules(name, known) if m.startswith("aenav.envs")}, name
