"""fix gsph/reference blend: a reset keeps the force continuous (the old reference's force at
the reset step, its jump faded out afterwards), and the extra force evaluations it makes leave
the particles' state alone."""
import numpy as np

from conftest import run_lmp
from test_mpi import SCENE, read_dump

# test_mpi's block, soft enough in yield to be flowing plastically at the first reset (step 20)
SOFT = "j2 E 70e9 nu 0.3 sigma0 2e6 H 5e8 rho 2700"
PAIR = "gsph stabilize 1 stabilize/length smallest"


def run(tmp_path, tag, refopt):
    work = tmp_path / tag
    work.mkdir()
    (work / "in.run").write_text(SCENE.format(procs="1 1 1", material=SOFT, pair=PAIR,
                                              refopt=" shape quadratic " + refopt) + """
compute q all property/atom sxx syy sxy epsp epsp_rate
run 20
write_dump all custom final.dump id x y z fx fy fz c_q[*] modify sort id format float %.17g
""")
    run_lmp(work / "in.run", work)
    return read_dump(work / "final.dump")


def test_reset_keeps_the_force_and_the_state(tmp_path):
    blended = run(tmp_path, "blend", "blend 10")    # resets at step 20
    none = run(tmp_path, "none", "every 40")        # no reset yet at step 20
    plain = run(tmp_path, "plain", "")              # resets at step 20, no blend
    # the same trajectory up to the reset step
    np.testing.assert_array_equal(blended[:, :4], none[:, :4])
    np.testing.assert_array_equal(plain[:, :4], none[:, :4])
    f = none[:, 4:7]
    fs = np.abs(f).max()
    # a plain reset changes the force (this is what blend removes) ...
    assert np.abs(plain[:, 4:7] - f).max() > 1e-4 * fs
    # ... blended, the step's force is the old reference's
    assert np.abs(blended[:, 4:7] - f).max() <= 1e-9 * fs
    # the block flows plastically here, and the two force evaluations of the blended reset
    # did not advance the plastic state (a second update would see a zero increment and set
    # the rate to zero)
    epsp, rate = none[:, 10], none[:, 11]
    assert epsp.max() > 0.0 and rate.max() > 0.0
    for k in range(7, 12):
        s = np.abs(none[:, k]).max()
        assert np.abs(blended[:, k] - none[:, k]).max() <= 1e-6 * s, f"column {k}"
