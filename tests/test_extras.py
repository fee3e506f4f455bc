"""Every command runs on the core dependencies alone, or names the extra it needs.

The commands run in a subprocess in which every module that only the extras
install cannot be imported, as on a machine where only ``pip install .`` ran.
"""

import importlib.metadata
import re
import subprocess
import sys

import pytest

from safeadmit_drake.errors import ScenarioError
from safeadmit_drake.extras import import_extra

BLOCKER = """
import importlib.abc, importlib.metadata, importlib.util, sys
blocked, hidden = set(sys.argv[1].split(",")), set(sys.argv[2].split(","))
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in blocked:
            raise ModuleNotFoundError(f"No module named {name!r}")
sys.meta_path.insert(0, Block())
find_spec = importlib.util.find_spec
importlib.util.find_spec = lambda name, *a: None if name.partition(".")[0] in blocked else find_spec(name, *a)
found = importlib.metadata.distribution
def distribution(name):
    if name.lower().replace("_", "-") in hidden:
        raise importlib.metadata.PackageNotFoundError(name)
    return found(name)
importlib.metadata.distribution = distribution
from safeadmit_drake.cli import main
sys.exit(main(sys.argv[3:]))
"""


def _requirement_name(requirement):
    return re.match(r"[A-Za-z0-9._-]+", requirement).group(0).lower().replace("_", "-")


def _closure(names):
    """The distributions ``names`` need, themselves included (those installed)."""
    seen, todo = set(), list(names)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        try:
            requirements = importlib.metadata.requires(name) or []
        except importlib.metadata.PackageNotFoundError:
            continue
        seen.add(name)
        todo += [_requirement_name(r) for r in requirements if "extra ==" not in r]
    return seen


def _distributions_only_extras_install():
    requirements = importlib.metadata.requires("safeadmit_drake")
    core = _closure(_requirement_name(r) for r in requirements if "extra ==" not in r)
    extras = _closure(
        _requirement_name(r) for r in requirements if "extra ==" in r and "safeadmit" not in r.lower()
    )
    return extras - core


def _modules_only_extras_install():
    only_extras = _distributions_only_extras_install()
    modules = set()
    for module, distributions in importlib.metadata.packages_distributions().items():
        if {d.lower().replace("_", "-") for d in distributions} <= only_extras:
            modules.add(module)
    return modules


def _run_without_extras(args):
    blocked = ",".join(sorted(_modules_only_extras_install()))
    hidden = ",".join(sorted(_distributions_only_extras_install()))
    return subprocess.run(
        [sys.executable, "-c", BLOCKER, blocked, hidden, *args], capture_output=True, text=True, timeout=300
    )


def test_the_blocked_modules_are_those_of_the_extras():
    assert "example-robot-data" in _distributions_only_extras_install()
    blocked = _modules_only_extras_install()
    assert {"dask", "pandas", "hypothesis", "pytest"} <= blocked
    assert not {"numpy", "scipy", "yaml", "pydrake", "matplotlib"} & blocked


@pytest.mark.parametrize(
    "command",
    [
        ["run", "paper-tracking", "--duration", "0.5"],
        ["verify", "paper-tracking", "--runs", "2"],
        ["sweep", "paper-tracking", "--grid", "duration=0.2,0.3"],
    ],
    ids=["run", "verify", "sweep"],
)
def test_each_command_runs_on_the_core_dependencies(tmp_path, command):
    done = _run_without_extras([*command, "--out", str(tmp_path / "out")])
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize(
    "command, extra",
    [
        (["run", "panda-box", "--duration", "0.1"], "robots"),
        (["sweep", "paper-tracking", "--grid", "duration=0.2", "--scheduler", "127.0.0.1:1"], "cluster"),
    ],
    ids=["panda-box", "scheduler"],
)
def test_a_command_that_needs_an_extra_names_it(tmp_path, command, extra):
    done = _run_without_extras([*command, "--out", str(tmp_path / "out")])
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert f"safeadmit_drake[{extra}]" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1


def test_import_extra_names_the_field_and_the_extra():
    with pytest.raises(ScenarioError, match=r"--scheduler: needs the 'cluster' extra.*\[cluster\]"):
        import_extra("a_module_that_is_not_there", "cluster", "--scheduler")
