"""fix gsph/wall arrive field: particles that reach a sticking platen after the start stick by
the field at their cells' faces (a penalty on x_h(X_f) - x_s), their centres left free. On 2
ranks with the cut through the particles held that way, across a restart, and against the
finite elements with contact (the side that rolls onto the platens is no longer pinned by
its centres)."""
import sys

import numpy as np
import pytest

from conftest import ROOT, run_lmp
from test_billet import run_billet
from test_mpi import billet_restart_scripts, read_dump

sys.path.insert(0, str(ROOT / "python"))
from gsph import billet  # noqa: E402

BEST = {"blend": 50, "hold": "centre", "weight": "volume", "remap": "field", "arrive": "field"}
# the script's end: how many particles the field holds, and the state
TAIL = """variable nh equal f_bot[5]+f_top[5]
print "FIELDHELD ${nh}"
write_dump all custom final.dump id x y z vx vy modify sort id format float %.17g
"""


def held(proc):
    return [float(ln.split()[1]) for ln in proc.stdout.splitlines() if ln.startswith("FIELDHELD")]


def test_arrive_field_two_ranks_and_restart(tmp_path):
    """Coarse billet, 3000 steps (strain 0.51; 16 particles held on the field): 2 ranks, the
    cut placed through the left side (balance x 0.27, so the field holds particles whose
    partners are ghosts), within 1e-9 L of serial; a restart at step 1550 continues within
    1e-11 L (measured 7e-13; test_mpi.test_billet_restart_continues without it)."""
    d = {k: tmp_path / k for k in ("np1", "np2", "split")}
    for p in d.values():
        p.mkdir()
        billet.write(p, resolution="coarse", **BEST)
    script = (d["np1"] / "in.billet").read_text()
    out = {}
    for np_ in (1, 2):
        cut = "balance 1.0 x 0.27\n" if np_ == 2 else ""
        (d[f"np{np_}"] / "in.run").write_text(
            script.replace("run 10000000", cut + "run 3000") + TAIL)
        out[np_] = held(run_lmp(d[f"np{np_}"] / "in.run", d[f"np{np_}"], np=np_))
    a, b = read_dump(d["np1"] / "final.dump"), read_dump(d["np2"] / "final.dump")
    assert out[1] == out[2] and out[1][0] >= 8
    assert a.shape == b.shape == (420, 6)
    assert np.abs(a[:, 1:3] - b[:, 1:3]).max() <= 1e-9 * billet.L
    # restart: the second half from the restart file
    sp = d["split"]
    first, second = billet_restart_scripts(script, 1550, 3000, TAIL)
    (sp / "in.first").write_text(first)
    run_lmp(sp / "in.first", sp)
    (sp / "in.second").write_text(second)
    assert held(run_lmp(sp / "in.second", sp)) == out[1]
    c = read_dump(sp / "final.dump")
    assert np.abs(a[:, 1:3] - c[:, 1:3]).max() <= 1e-11 * billet.L


def test_arrive_field_brings_the_rolled_side_nearer_the_fe(tmp_path):
    """Coarse structured billet to 0.55 with the best options, arrivals held whole (centre) and
    on the field: the mean / largest distance from the finite elements with contact at 0.5
    (measured 0.20 / 0.9 and 0.12 / 0.4 spacings) falls by at least a quarter / two fifths;
    the particles that rolled on are no longer pinned where their centres met the platen."""
    pytest.importorskip("scipy")
    args = ["--strain-end", "0.55", "--blend", "50", "--wall-hold", "centre", "--weight",
            "volume", "--remap", "field"]
    dist = {}
    for arrive in ("centre", "field"):
        s = run_billet(tmp_path / arrive, *args, "--arrive", arrive)
        assert s["arrive"] == arrive
        dist[arrive] = {round(r[0], 2): r[1:] for r in s["fe_position_error"]}[0.5]
    assert dist["field"][0] < 0.75 * dist["centre"][0]
    assert dist["field"][1] < 0.6 * dist["centre"][1]
    text = (tmp_path / "field" / "in.billet").read_text()
    assert "stick hold centre arrive field 100" in text


@pytest.mark.parametrize("arrangement", ["structured", "unstructured"])
def test_best_set_carries_the_coarsest_billet_past_0_9(tmp_path, arrangement):
    """With the most accurate option set (BEST with kernels that follow F and pulled-back cells)
    the billet of 10 particles across reaches the end of the run (0.92) without its indicator
    tripping, on both arrangements; so do 12, 14 and 16 across, not 18 (unstructured) and finer
    (tools/study_billet_across.sh). It does so while following the finite elements: mean
    distance 0.20 / 0.38 of its spacing at 0.6 / 0.7 (structured). Narrowly: the structured
    billet's least ratio over the run is 0.554 (at 0.897; threshold 0.5), the unstructured
    one's 0.94."""
    s = run_billet(tmp_path / "b", "--resolution", "10", "--arrangement", arrangement,
                   "--blend", "50", "--wall-hold", "centre", "--weight", "volume", "--remap",
                   "field", "--kernels", "metric", "--cells", "pullback", "--arrive", "field")
    assert s["stable"] and s["unstable_at"] is None
    assert s["max_stable_strain"] > 0.9
    fe = {round(r[0], 2): r[1] for r in s["fe_position_error"]}
    assert fe[0.6] < 0.3 and fe[0.7] < 0.6, fe
