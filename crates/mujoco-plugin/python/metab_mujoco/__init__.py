"""metab's metabolic-power sensor plugin `metab.energy` for MuJoCo 3.17.0 and 4.2.0, and
the energy models (UMB03, UMB10, UCHIDA16, BHARGAVA04) on numpy arrays.

    import mujoco                  # on 4.x this alone registers the plugin (entry point)
    import metab_mujoco
    metab_mujoco.load()            # 3.17, or to be explicit: registers it (once)
    model = mujoco.MjModel.from_xml_path("arm.xml")   # with <extension><plugin plugin="metab.energy">

The plugin library is this package's native module; `path()` gives its file for
`mujoco.mj_loadPluginLibrary` or MuJoCo's plugin folder. It does not link libmujoco:
it uses the one `import mujoco` loaded, after checking its `mj_version()` against the
releases it was built for (`load()` raises RuntimeError naming both on a mismatch).
"""

import numpy as np

import mujoco  # noqa: F401  (loads libmujoco first: the native module uses it)

from . import _native

__all__ = ["path", "load", "rates", "mujoco_release", "PLUGIN_NAME"]

PLUGIN_NAME = _native.PLUGIN_NAME


def path():
    """The plugin library's file (the native module)."""
    return _native.__file__


def load():
    """Makes sure `metab.energy` is registered with MuJoCo (importing this package already
    does; loading again is harmless). Returns the library's path.

    Raises RuntimeError when this library was not built for the MuJoCo release that
    `import mujoco` loaded (the message names both): then nothing is registered."""
    error = _native.load_error()
    if error is not None:
        raise RuntimeError(f"{PLUGIN_NAME}: {error}")
    if not _native.is_registered():
        mujoco.mj_loadPluginLibrary(path())
    return path()


def mujoco_release():
    """The MuJoCo release the plugin is registered with ("4.2.0"), or None."""
    return _native.mujoco_release()


def rates(ft_percent, mass_kg, stim, act, lce, lce_opt, vce, fce, fiso,
          model="umb03", aerobic_factor=1.5, fmax_n=0.0, fpe=None):
    """Energy rates (W/kg) of one muscle over arrays of states (SI units, vce < 0 while
    shortening). Returns a dict of numpy arrays: activation, maintenance, sl, work, total.

    `fpe` (optional) is the passive fibre force of each state, N; only the bhargava04
    models read it (their shortening-heat coefficient takes fce + fpe, as OpenSim's
    Bhargava2004 probes do). None means 0.
    """
    def col(x):
        return np.ascontiguousarray(x, dtype=np.float64).ravel().tolist()

    cols = [col(x) for x in (stim, act, lce, lce_opt, vce, fce, fiso)]
    out = _native.rates(ft_percent, mass_kg, *cols, model=model,
                        aerobic_factor=aerobic_factor, fmax_n=fmax_n,
                        fpe=None if fpe is None else col(fpe))
    return dict(zip(["activation", "maintenance", "sl", "work", "total"],
                    (np.asarray(o) for o in out)))
