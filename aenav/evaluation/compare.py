"""Every policy on the same episodes of the named suites: the rates, path ratios and latency
behind ``aenav evaluate``'s ``eval.json`` and ``eval.md``."""

from __future__ import annotations

import fnmatch
import json
from pathlib import Path
from types import EllipsisType

from tqdm.auto import tqdm

from aenav.evaluation.metrics import episode_metrics, latency
from aenav.evaluation.policies import load_policy
from aenav.evaluation.rollout import is_privileged, rollout
from aenav.evaluation.suites import make_suites
from aenav.io import atomic_write_text
from aenav.task import NavConfig
from aenav.task.outcomes import OUTCOMES

COLUMNS = (*OUTCOMES, "unreachable", "path_ratio_median", "steps_mean")


def evaluate(policies: list[str], suites: list[str], episodes: int, *, maps_dir=None, device="cpu",
             progress: bool = True, latency_calls: int = 200, partial: Path | None = None,
             track_bins: int | EllipsisType | None = ...) -> dict:  # fmt: skip
    """Each policy on each suite, then its latency. With ``partial``, the results so far are saved
    there after each (policy, suite) and each latency, and what that file already holds is not run
    again: an evaluation of hours resumes where it was stopped. Every (policy, suite) is a function of
    the policy and the suite's seeds alone, so a resumed evaluation gives the same rates as one run.
    ``track_bins``: as :func:`~aenav.evaluation.policies.load_policy`'s, for every policy."""
    settings = evaluation_settings(policies, suites, episodes, maps_dir=maps_dir, device=device,
                                   latency_calls=latency_calls, track_bins=track_bins)  # fmt: skip
    results: dict = {"episodes": episodes, "suites": {}, "latency": {}, "privileged": []}
    if partial is not None and Path(partial).exists():
        results = resumed(Path(partial), settings)
    loaded = [load_policy(spec, track_bins=track_bins) for spec in policies]
    results["privileged"] = [name for name, policy in loaded if is_privileged(policy)]
    grid_size = next((p.grid_size for _, p in loaded if hasattr(p, "grid_size")), 40)
    bar = tqdm(total=len(loaded) * len(make_suites(suites, grid_size=grid_size, maps_dir=maps_dir)),
               desc="evaluate", disable=not progress)  # fmt: skip
    for name, policy in loaded:
        # The suites are rebuilt for every policy, so that each meets exactly the same episodes.
        for suite in make_suites(suites, grid_size=grid_size, maps_dir=maps_dir, device=device):
            if name not in results["suites"].get(suite.name, {}):
                done = rollout(suite.task, policy, episodes, record_obstacles=False)
                results["suites"].setdefault(suite.name, {})[name] = episode_metrics(done, suite.task.config)
                save_partial(partial, settings, results)
            bar.update()
        if name not in results["latency"]:
            config = NavConfig(grid_size=grid_size)
            results["latency"][name] = latency(policy, config, calls=latency_calls, device=device)
            save_partial(partial, settings, results)
    bar.close()
    # In the order of a run from scratch, whatever a resumed or redone run added last.
    names, order = [name for name, _ in loaded], list(results["suites"])
    results["suites"] = {suite: {n: results["suites"][suite][n] for n in names if n in results["suites"][suite]}
                         for suite in order}  # fmt: skip
    results["latency"] = {n: results["latency"][n] for n in names if n in results["latency"]}
    return results


def evaluation_settings(policies: list[str], suites: list[str], episodes: int, *, maps_dir=None, device="cpu",
                        latency_calls: int = 200, track_bins: int | EllipsisType | None = ...) -> dict:  # fmt: skip
    """What makes two evaluations the same one (a partial file is resumed only by its own)."""
    settings = {"policies": list(policies), "suites": list(suites), "episodes": episodes,
                "maps_dir": None if maps_dir is None else str(maps_dir), "device": str(device),
                "latency_calls": latency_calls}  # fmt: skip
    if track_bins is not ...:  # (absent by default: the partial files of older evaluations still resume)
        settings["track_bins"] = track_bins
    return settings


def redo(finished: dict, patterns: list[str], partial: Path, settings: dict) -> list[str]:
    """Write ``partial`` from a finished evaluation's results less the ``POLICY/SUITE`` entries that
    match one of the fnmatch ``patterns`` (and the latency of each policy they hit), so that resuming
    runs just those: after a change that only they can see. Returns the entries dropped; patterns that
    match none are refused (a typo would otherwise redo nothing)."""
    if not isinstance(finished.get("suites"), dict):
        raise ValueError("--redo needs a finished evaluation (an eval.json with its suites)")
    # (privileged is found again from the policies; older files lack it)
    results = json.loads(json.dumps({"episodes": finished.get("episodes"), "suites": finished["suites"],
                                     "latency": finished.get("latency", {}), "privileged": []}))  # fmt: skip
    entries = [f"{policy}/{suite}" for suite, by_policy in results["suites"].items() for policy in by_policy]
    dropped: list[str] = []
    for pattern in patterns:
        if "/" not in pattern:
            raise ValueError(f"--redo takes POLICY/SUITE patterns (such as '*+shield/moving_*'), got {pattern!r}")
        dropped += [hit for hit in fnmatch.filter(entries, pattern) if hit not in dropped]
    if not dropped:
        raise ValueError(f"--redo {','.join(patterns)!r} matches no entry of the evaluation ({', '.join(entries)})")
    for entry in dropped:
        policy, suite = entry.split("/", 1)
        del results["suites"][suite][policy]
        results["latency"].pop(policy, None)
    save_partial(partial, settings, results)
    return dropped


def resumed(partial: Path, settings: dict) -> dict:
    """The results saved in ``partial``, refused (naming what differs) when another evaluation wrote them."""
    try:
        saved = json.loads(partial.read_text())
        old, results = saved["settings"], saved["results"]
    except (json.JSONDecodeError, KeyError, TypeError) as err:
        raise ValueError(f"{partial} is not a partial evaluation ({err}): delete it to start afresh") from err
    for key, value in settings.items():
        if old.get(key) != value:
            raise ValueError(f"{partial} holds another evaluation's results ({key} {old.get(key)!r}, not {value!r}): "
                             "delete it to start afresh, or run that evaluation again to resume it")  # fmt: skip
    return results


def save_partial(partial: Path | None, settings: dict, results: dict) -> None:
    """Written whole or not at all, so a stop leaves the last save."""
    if partial is not None:
        atomic_write_text(json.dumps({"settings": settings, "results": results}, indent=1) + "\n", partial)


def markdown(results: dict, command: str) -> str:
    lines = [f"# Evaluation ({results['episodes']} episodes per suite)", "", f"Command: `{command}`", ""]
    privileged = set(results.get("privileged", []))
    if privileged:
        lines += ["*(privileged)*: handed the true obstacle state, not a policy to deploy: an upper bound.", ""]

    def shown(policy: str) -> str:
        return f"{policy} *(privileged)*" if policy in privileged else policy

    lines += ["| suite | policy | " + " | ".join(COLUMNS) + " |", "| --- | --- |" + " ---: |" * len(COLUMNS)]
    for suite, by_policy in results["suites"].items():
        for policy, m in by_policy.items():
            ratio = "–" if m["path_ratio_median"] is None else f"{m['path_ratio_median']:.3f}"
            values = [f"{m[c]:.1%}" for c in OUTCOMES] + [str(m["unreachable"]), ratio, f"{m['steps_mean']:.1f}"]
            lines.append(f"| {suite} | {shown(policy)} | " + " | ".join(values) + " |")
    lines += ["", "| policy | one robot p50 (ms) | one robot p99 (ms) | per robot at B = 1024 (µs) |",
              "| --- | ---: | ---: | ---: |"]  # fmt: skip
    for policy, lat in results["latency"].items():
        lines.append(f"| {shown(policy)} | {lat['one_robot_p50_ms']:.3f} | {lat['one_robot_p99_ms']:.3f} | "
                     f"{lat['per_robot_at_1024_us']:.2f} |")  # fmt: skip
    return "\n".join([*lines, ""])
