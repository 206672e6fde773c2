"""A policy folder is checked against its own network.json and against the env it runs in."""

import json
import shutil
from pathlib import Path

import pytest

from multilift.envs import make_env
from multilift.train.checkpoint import load_policy

COMMITTED = Path(__file__).resolve().parents[2] / "reports/policies/paper_accbr_partial_h3/policy"


@pytest.fixture(scope="module")
def paper_env():
    return make_env(team=3, history=3)  # the committed policy's task


def test_policy_fits_its_own_task(paper_env):
    assert load_policy(COMMITTED, paper_env) is not None


@pytest.mark.parametrize("task,message", [
    ({"team": 3, "history": 5}, r"history=5\): obs_size: policy 135, env 225"),
    ({"team": 4, "history": 3}, r"num_agents: policy 3, env 4; obs_size: policy 135, env"),
    ({"team": 3, "action_space": "vel"}, r"action_space=vel.*: action_size: policy 5, env 3"),
])
def test_policy_for_another_task_is_refused_naming_both(task, message):
    with pytest.raises(ValueError, match=f"the policy in {COMMITTED} does not fit.*{message}"):
        load_policy(COMMITTED, make_env(**task))


def test_edited_network_sizes_are_named(tmp_path, paper_env):
    folder = tmp_path / "policy"
    shutil.copytree(COMMITTED, folder)
    spec = json.loads((folder / "network.json").read_text())
    edited = {**spec, "hidden": [*spec["hidden"][:-1], spec["hidden"][-1] + 1]}
    (folder / "network.json").write_text(json.dumps(edited))
    last = len(spec["hidden"]) - 1
    with pytest.raises(ValueError, match=rf"weights.npz does not match .*network.json.*"
                       rf"hidden_{last}/kernel: \(\d+, {spec['hidden'][-1]}\) \(expected"):
        load_policy(folder, paper_env)
