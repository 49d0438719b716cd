"""The compiler, runs, comparisons and studies from Python: the same plans, numbers and
messages as the command line, and results that load into pandas in one line."""

import json
import os
import shutil
import subprocess

import pandas
import pytest

import subsume

BROKEN = """architecture broken {
    robot obelix
    behavior wander {
        applicable always
        reward { +1 if action == forwards
                  0 otherwise }
    }
    subsumption { wander }
}
"""


def test_compile_gives_the_plan_or_the_diagnostics(subsume_binary, tmp_path):
    compiled = subsume.compile("obelix6")
    assert compiled.ok and compiled.plan["architecture"] == "obelix6"
    shown = subprocess.run([subsume_binary, "compile", "obelix6", "--emit", "plan"], check=True, capture_output=True, text=True)
    assert compiled.plan_text == shown.stdout
    failed = subsume.compile(BROKEN)
    assert not failed.ok and failed.plan is None
    [diagnostic] = failed.diagnostics
    assert (diagnostic.code, diagnostic.line, diagnostic.column) == ("E0105", 5, 34)
    assert BROKEN[diagnostic.span[0]:diagnostic.span[1]] == "forwards"
    assert diagnostic.hints[0] == "did you mean `forward`?"
    path = tmp_path / "broken.arch"
    path.write_text(BROKEN)
    checked = subprocess.run([subsume_binary, "--color", "never", "check", str(path)], capture_output=True, text=True)
    assert checked.returncode == 1
    assert subsume.compile(path).rendered.strip() in checked.stderr, "the same rendering as `subsume check`"
    assert subsume.format(BROKEN).count("\n") > BROKEN.count("\n")


def test_run_gives_the_numbers_of_subsume_run(subsume_binary, tmp_path):
    result = subsume.run("obelix3", "sparse", trials=2, steps=80, seed=9, sets=["learner.beta=0.3"])
    written = tmp_path / "run.json"
    subprocess.run(
        [subsume_binary, "run", "obelix3", "--world", "sparse", "--trials", "2", "--steps", "80", "--seed", "9",
         "--set", "learner.beta=0.3", "--json", str(written)],
        check=True, capture_output=True,
    )
    assert result.data == json.loads(written.read_text())
    frame = result.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and len(frame) == 1
    assert frame.loc[0, "measures.distance_ft" if "measures.distance_ft" in frame else "distance_ft"] > 0
    assert "behaviors.pusher.average_reward" in frame.columns
    traced = subsume.run("obelix3", "sparse", trials=1, steps=10, trace=True)
    assert len(traced.trace["trials"][0]["actions"]) == 10


def test_ab_and_study_load_into_pandas():
    comparison = subsume.ab("obelix3", "monolithic", world="sparse", seeds=4, trials=1, steps=60)
    frame = comparison.to_pandas()
    assert {"measure", "unit", "direction", "difference", "verdict"} <= set(frame.columns)
    assert set(frame["verdict"]) <= {"too_few_seeds", "constant"}, "4 seeds are too few for a verdict"
    per_seed = comparison.to_pandas(per_seed=True)
    assert len(per_seed) == 4 * len(frame)
    result = subsume.study("m97", seeds=2, arguments=["--replay-seeds", "none"])
    table = result.to_pandas()
    assert {"study", "experiment", "measure", "mean", "ci95_low", "ci95_high"} <= set(table.columns)
    assert (table["n"] <= 2).all() and (table["n"] == 2).any()
    # With no `out`, the report went to a new temporary folder, which is the caller's to remove.
    assert os.path.isfile(os.path.join(result.out, "results.json"))
    shutil.rmtree(result.out)


def test_errors_carry_the_command_lines_messages():
    with pytest.raises(subsume.SubsumeError, match="error\\[E0105\\]"):
        subsume.run(BROKEN, "original")
    with pytest.raises(subsume.SubsumeError, match="unknown"):
        subsume.run("obelix3", "original", sets=["learner.alpha=1"])
    with pytest.raises(subsume.SubsumeError, match="nothing-here"):
        subsume.ab("obelix3", "nothing-here", world="sparse", seeds=2)
    with pytest.raises(subsume.SubsumeError, match="(?s)error\\[E0105\\].*has errors; nothing was run"):
        subsume.ab("obelix3", BROKEN, world="sparse", seeds=2)
