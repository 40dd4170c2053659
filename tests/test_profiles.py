"""Simulation profiles: chosen by name, recorded in every run, sourced line by line, and the
``ideal`` profile reproducing the paper's world sample for sample."""

import re

import pytest
import yaml

from fdd.config.campaign import load_campaign
from fdd.config.sim import load_sim_config, profile_names
from fdd.dataset.batch import plan_request
from fdd.errors import ConfigError
from fdd.paths import CONFIG_DIR, PROFILE_DIR
from tests.guards import (
    GUARD_RUNS,
    PAPER_SCENARIOS,
    RERECORD,
    covered,
    digest,
    digests_here,
    recorded,
    require_recorded_versions,
    simulate,
)


def test_profiles_ship_ideal_and_stretch():
    assert {"ideal", "stretch"} <= set(profile_names())
    assert load_sim_config().profile == "ideal"
    assert load_sim_config(profile="stretch").profile == "stretch"


def test_an_unknown_profile_lists_the_known_ones():
    with pytest.raises(ConfigError, match=r"--profile must be one of .*ideal.*stretch.*'moon'"):
        load_sim_config(profile="moon")


def test_a_campaign_names_a_known_profile(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("description: x\nseed: 0\nlayout: fixed\nprofile: moon\n"
                    "scenarios: [{scenario: normal}]\n")  # fmt: skip
    with pytest.raises(ConfigError, match=r"c.yaml: profile: must be one of"):
        load_campaign(path)


def test_the_profile_is_in_the_config_hash_and_the_run_metadata():
    ideal = plan_request(faults=["normal"], runs=1, duration=5)[0]
    stretch = plan_request(faults=["normal"], runs=1, duration=5, profile="stretch")[0]
    assert (ideal.sim.profile, stretch.sim.profile) == ("ideal", "stretch")
    assert ideal.config_hash != stretch.config_hash
    camp = plan_request(campaign=CONFIG_DIR / "campaigns" / "paper_stretch.yaml", runs=1)[0]
    assert camp.sim.profile == "stretch" and camp.layout_seed == camp.seed  # per-run rooms
    forced = plan_request(campaign=CONFIG_DIR / "campaigns" / "paper_stretch.yaml", runs=1,
                          profile="ideal")[0]  # fmt: skip
    assert forced.sim.profile == "ideal"


def test_the_profile_cannot_be_set_inside_sim_yaml(tmp_path):
    path = tmp_path / "sim.yaml"
    path.write_text((CONFIG_DIR / "sim.yaml").read_text() + "profile: stretch\n")
    with pytest.raises(ConfigError, match="profile: set by --profile"):
        load_sim_config(path)


@pytest.mark.parametrize("name", ["stretch", "randomised", "unseen_base"])
def test_every_parameter_of_a_realistic_profile_names_its_source_or_assumption(name):
    lines = (PROFILE_DIR / f"{name}.yaml").read_text().splitlines()
    data = yaml.safe_load("\n".join(lines))
    assert data  # a real profile, not an empty one
    for n, line in enumerate(lines, 1):
        body = line.split("#")[0]
        if re.match(r"\s*[\w.]+:\s*\S", body) and not body.startswith("extends:"):
            assert "#" in line, f"{name}.yaml line {n} has no source: {line.strip()}"


def test_a_run_does_not_depend_on_the_machines_blas_kernel_or_simd_level():
    # OpenBLAS's kernel and numpy's SIMD loops follow the CPU; forcing the oldest kernel
    # (Nehalem: no AVX) and numpy's baseline loops (no AVX2) must change no byte of a run.
    import json
    import os
    import subprocess
    import sys

    from fdd.paths import REPO_ROOT

    env = os.environ | {
        "OPENBLAS_CORETYPE": "Nehalem",
        "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
    }
    code = "import json; from tests.guards import digests_here as d; print(json.dumps(d()))"
    out = subprocess.run([sys.executable, "-c", code], cwd=REPO_ROOT, env=env, check=True,
                         capture_output=True, text=True).stdout  # fmt: skip
    assert json.loads(out.strip().splitlines()[-1]) == digests_here()


def test_numpy_runs_no_avx512_loops_here():
    import os

    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    import fdd

    assert os.environ["NPY_DISABLE_CPU_FEATURES"] == fdd.AVX512  # set before numpy loaded
    assert set(fdd.AVX512.split()) & set(__cpu_dispatch__)  # names this numpy dispatches
    assert not __cpu_features__.get("X86_V4", False)  # the cap held (on an AVX-512 CPU)


# `ideal` must give the paper's world bit for bit. The digests are recorded since the
# simulation stopped calling BLAS (issue 16, fdd.portable): those of commit 757be90, made before
# profiles existed, held on the Intel machines of their time and not on an AMD EPYC with AVX2,
# whose OpenBLAS kernel rounds ray directions and particle means in other last bits.
@pytest.mark.parametrize("run", GUARD_RUNS, ids=lambda r: r.key)
def test_every_guarded_run_gives_its_recorded_bytes(run):
    require_recorded_versions("simulation")
    result = simulate(run)
    assert covered(run, result), f"{run.key} no longer exercises {run.covers}: choose another"
    assert digest(result.columns) == recorded()["simulation"]["digests"][run.key], (
        f"{run.key} changed: if it was meant to, record again with `{RERECORD}`"
    )


def test_ideal_is_the_papers_world():
    # The ideal guards are the paper's scenarios: the bytes README's "bit for bit" stands on.
    assert load_sim_config().profile == "ideal"
    ideal = {r.scenario for r in GUARD_RUNS if r.profile == "ideal"}
    assert set(PAPER_SCENARIOS) <= ideal
    assert {r.key for r in GUARD_RUNS} == set(recorded()["simulation"]["digests"])
