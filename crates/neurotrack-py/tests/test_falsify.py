"""Requirements and the falsifier from Python: the margins of a run equal the CLI's, a falsify
spec as a dict equals the same spec as a file given to the CLI, and bad specs raise ConfigError
before anything is written."""

import json
import subprocess

import pytest

import neurotrack as nt

SPEC = {
    "name": "fz",
    "base": "paper",
    "controllers": ["c30", "kanayama"],
    "duration": 12.0,
    "requirements": {"omega_max": 3.0, "error_after": {"t": 10.0, "bound": 0.05}},
    "falsify": {
        "budget": 16,
        "seed": 2,
        "params": {
            "disturbance.d1.sines.0.amp": [0.0, 0.69],
            "disturbance.d1.sines.0.freq": [0.1, 6.0],
        },
    },
}

TOML = """name = "fz"
base = "paper"
controllers = ["c30", "kanayama"]
duration = 12.0
[requirements]
omega_max = 3.0
error_after = { t = 10.0, bound = 0.05 }
[falsify]
budget = 16
seed = 2
[falsify.params]
"disturbance.d1.sines.0.amp" = [0.0, 0.69]
"disturbance.d1.sines.0.freq" = [0.1, 6.0]
"""


def test_run_requirements_equal_the_cli(tmp_path, cli):
    scn = nt.Scenario.preset("paper")
    scn.set("duration", 12.0)
    scn.set("requirements", {"error_after": {"t": 10.0, "bound": 0.02}, "v_max": 1.3})
    r = nt.run(scn, controller="c30", series=False)
    assert set(r.requirements) == {"error_after", "v_max"}
    assert r.requirements["error_after"]["satisfied"] is (r.requirements["error_after"]["margin"] >= 0)
    path = tmp_path / "s.toml"
    path.write_text(scn.to_toml())
    subprocess.run([str(cli), "run", "--config", str(path), "--controller", "c30", "--out", str(tmp_path / "o")], check=True, capture_output=True)
    on_disk = json.loads((tmp_path / "o" / "metrics.json").read_text())
    assert on_disk["requirements"] == r.requirements
    assert nt.run(nt.Scenario.preset("paper"), controller="c30", duration=1.0).requirements == {}


def test_falsify_from_a_dict_equals_the_cli_on_the_file(tmp_path, cli):
    got = nt.falsify(SPEC, tmp_path / "py")
    path = tmp_path / "fz.toml"
    path.write_text(TOML)
    done = subprocess.run([str(cli), "falsify", "--config", str(path), "--out", str(tmp_path / "cli")], capture_output=True, text=True)
    want = json.loads((tmp_path / "cli" / "falsify.json").read_text())
    assert got == want
    assert done.returncode == (5 if want["violated"] else 0), done.stderr
    assert (tmp_path / "py" / "search.csv").read_bytes() == (tmp_path / "cli" / "search.csv").read_bytes()
    assert [c["controller"] for c in got["controllers"]] == ["c30", "kanayama"]
    # The file form gives the same.
    assert nt.falsify(path, tmp_path / "file") == got


def test_bad_falsify_specs_raise_config_error_and_write_nothing(tmp_path):
    bad = json.loads(json.dumps(SPEC))
    bad["falsify"]["params"]["disturbance.d1.sines.0.amp"] = [0.0, 0.8]
    with pytest.raises(nt.ConfigError) as e:
        nt.falsify(bad, tmp_path / "x")
    assert e.value.field == "falsify.params"
    assert "disturbance.d1.sines.0.amp = 0.8" in str(e.value)
    assert not (tmp_path / "x").exists()
    bad = json.loads(json.dumps(SPEC))
    bad["falsify"]["budget"] = 3
    with pytest.raises(nt.ConfigError) as e:
        nt.falsify(bad, tmp_path / "y")
    assert e.value.field == "falsify.budget"
