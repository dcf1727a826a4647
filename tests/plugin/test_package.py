"""Tests of the pip-installed package `metab_mujoco` (the wheel `pip wheel
crates/mujoco-plugin` builds), run by scripts/test-plugin after installing it into the
venv of each MuJoCo release (3.17.0, 4.2.0). The last line is `N passed, N failed`."""

import subprocess
import sys

import numpy as np

from harness import check, finish  # noqa: E402 - the shared check harness


def readme_example():
    """The python block of the README's "Use it from Python MuJoCo" section."""
    import os
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    text = open(os.path.join(root, "README.md")).read()
    section = text[text.index("## Use it from Python MuJoCo"):]
    block = section[section.index("```python\n") + len("```python\n"):]
    return block[: block.index("```")]


README_EXAMPLE = readme_example()


@check
def readme_example_runs_in_a_fresh_interpreter():
    r = subprocess.run([sys.executable, "-c", README_EXAMPLE], capture_output=True,
                       text=True, timeout=120)
    assert len(README_EXAMPLE.strip().splitlines()) <= 12, README_EXAMPLE
    assert r.returncode == 0, r.stderr
    watts, _, joules = r.stdout.split()[0], None, r.stdout.split()[3]
    assert float(watts) > 0 and float(joules) > 0, r.stdout


@check
def path_and_load():
    import metab_mujoco
    p = metab_mujoco.path()
    assert p.endswith(".so"), p
    assert metab_mujoco.load() == p
    assert metab_mujoco.load() == p  # twice: harmless
    assert metab_mujoco._native.is_registered()
    assert metab_mujoco.PLUGIN_NAME == "metab.energy"


@check
def rates_on_arrays_match_the_energy_crate():
    import metab_mujoco
    # metab-energy's doc example: soleus (20 % FT), fully active, shortening at
    # 12 LCEOPT/s, S = 1: heat 161.2 W/kg, no force so no work.
    n = 1000
    one = np.ones(n)
    r = metab_mujoco.rates(20.0, 0.5, stim=one, act=one, lce=0.055 * one, lce_opt=0.055 * one,
                           vce=-12 * 0.055 * one, fce=0 * one, fiso=one, aerobic_factor=1.0)
    assert r["total"].shape == (n,)
    assert np.allclose(r["total"], 161.2, atol=1e-9), r["total"][:3]
    s = r["activation"] + r["maintenance"] + r["sl"] + r["work"]
    assert np.array_equal(s, r["total"])
    try:
        metab_mujoco.rates(20.0, 0.5, [1], [1], [0.05], [0.05], [0], [0], [1], model="umb99")
    except ValueError as e:
        assert "attribute `model`" in str(e), e
    else:
        raise AssertionError("umb99 accepted")


MODEL = """<mujoco><extension><plugin plugin="metab.energy"><instance name="e"/></plugin>
</extension><worldbody><body><joint name="j" type="slide" axis="1 0 0" range="-0.05 0.05"/>
<geom type="sphere" size="0.02" mass="0.5"/></body></worldbody><actuator><muscle name="m"
joint="j" lengthrange="-0.05 0.05"/></actuator><sensor><plugin instance="e"/></sensor>
</mujoco>"""


@check
def registered_with_the_running_release():
    import mujoco
    import metab_mujoco
    assert metab_mujoco.mujoco_release() == mujoco.__version__, (
        metab_mujoco.mujoco_release(), mujoco.__version__)
    assert metab_mujoco._native.load_error() is None
    assert metab_mujoco._native.built_for() == "3.17.0 and 4.2.0"


@check
def on_4x_import_mujoco_alone_makes_it_available():
    import mujoco
    code = ("import mujoco\n"
            f"m = mujoco.MjModel.from_xml_string({MODEL!r})\n"
            "print('LOADED', m.nsensordata)\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120)
    if int(mujoco.__version__.split(".")[0]) >= 4:
        assert r.returncode == 0 and "LOADED" in r.stdout, r.stderr
        assert "metab" not in r.stderr, r.stderr  # no warning, no failed entry point
    else:
        # 3.17 has no entry-point hook: metab_mujoco.load() is needed there.
        assert r.returncode != 0 and "metab.energy" in r.stderr, (r.stdout, r.stderr)


@check
def importing_the_package_first_warns_of_nothing():
    # `import metab_mujoco` imports mujoco, whose 4.x entry points then run while this
    # package is half initialised (its entry point is made for that).
    r = subprocess.run([sys.executable, "-c", "import metab_mujoco; metab_mujoco.load()"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stderr == "", r.stderr


@check
def load_raises_when_the_library_does_not_fit_the_running_mujoco():
    # What load() and the entry point do with the native module's answer (a real
    # mismatch, a library built for one release under another, is
    # test_versions.py's `refused`, at the C level).
    import metab_mujoco
    from metab_mujoco import _entry
    native = metab_mujoco._native
    saved = native.load_error
    message = ("this library is built for MuJoCo 3.17.0 and 4.2.0, but the process runs "
               "MuJoCo 4.1.0 (libmujoco.so.4.1.0): not registered")
    native.load_error = lambda: message
    try:
        for f in (metab_mujoco.load, _entry.register):
            try:
                f()
            except RuntimeError as e:
                assert str(e) == f"metab.energy: {message}", e
            else:
                raise AssertionError(f"{f.__name__} did not raise")
    finally:
        native.load_error = saved


@check
def requires_exactly_the_releases_it_has_bindings_for():
    from importlib.metadata import requires
    reqs = requires("metab-mujoco")
    pins = [r for r in reqs if r.startswith("mujoco")]
    assert pins == ["mujoco!=4.0.*,!=4.1.*,<=4.2.0,>=3.17.0"] or pins == [
        "mujoco>=3.17.0,!=4.0.*,!=4.1.*,<=4.2.0"], reqs


@check
def passive_fibre_force_enters_bhargava04_alpha_only():
    import metab_mujoco
    # 0.6 of 700 N active plus 250 N passive, shortening at 0.3 m/s, FMAX 2000 N, 0.5 kg.
    n = 4
    one = np.ones(n)
    state = dict(stim=0.9 * one, act=0.6 * one, lce=0.104 * one, lce_opt=0.08 * one,
                 vce=-0.3 * one, fce=700 * one, fiso=0.8 * one)
    fpe = 250 * one
    for model, alpha, alpha0 in [
        ("bhargava04", 0.25 * 950, 0.25 * 700),
        ("bhargava04-force-dependent", 0.16 * 0.8 * 2000 * 0.6 + 0.18 * 950,
         0.16 * 0.8 * 2000 * 0.6 + 0.18 * 700),
    ]:
        r0 = metab_mujoco.rates(35.0, 0.5, **state, model=model, fmax_n=2000.0)
        r = metab_mujoco.rates(35.0, 0.5, **state, model=model, fmax_n=2000.0, fpe=fpe)
        assert np.allclose(r["sl"], alpha * 0.3 / 0.5, rtol=1e-12), (model, r["sl"])
        assert np.allclose(r0["sl"], alpha0 * 0.3 / 0.5, rtol=1e-12), (model, r0["sl"])
        assert np.array_equal(r["work"], r0["work"])
    for model in ["umb03", "umb10", "uchida16"]:
        r0 = metab_mujoco.rates(35.0, 0.5, **state, model=model)
        r = metab_mujoco.rates(35.0, 0.5, **state, model=model, fpe=fpe)
        assert all(np.array_equal(r[k], r0[k]) for k in r), model
    try:
        metab_mujoco.rates(35.0, 0.5, **state, model="bhargava04", fpe=[1.0])
    except ValueError as e:
        assert "fpe" in str(e), e
    else:
        raise AssertionError("a short fpe accepted")
    try:
        metab_mujoco.rates(35.0, 0.5, **state, model="bhargava04", fpe=-1 * one)
    except ValueError as e:
        assert "fpe_n" in str(e), e
    else:
        raise AssertionError("a negative fpe accepted")


finish()
