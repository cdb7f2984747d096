"""The benchmark scripts run and write their tables (speed is measured by them, never asserted here)."""

from __future__ import annotations

import json

import pytest

from aenav.bench import ae_throughput, env_throughput


@pytest.mark.parametrize("module, name", [(env_throughput, "env_throughput"), (ae_throughput, "ae_throughput")])
def test_benchmark_writes_table_and_json(tmp_path, module, name):
    module.main(["--quick", "--out", str(tmp_path)])
    payload = json.loads((tmp_path / f"{name}.json").read_text())
    assert payload["command"].startswith(f"python -m aenav.bench.{name} --quick")
    assert (tmp_path / f"{name}.md").read_text().startswith("# ")
