"""The `mujoco.plugins` entry point, which MuJoCo 4.x runs at the end of `import mujoco`.

It does not import `mujoco` itself: when `import metab_mujoco` is what first imports
mujoco, the package is still half initialised while this runs, and its `load()` is not
there yet. Loading the native module registers the plugin (or, for a MuJoCo release it
was not built for, leaves the reason in `load_error()`, raised here: mujoco turns it
into a RuntimeWarning naming both releases).
"""


def register():
    from . import _native

    error = _native.load_error()
    if error is not None:
        raise RuntimeError(f"{_native.PLUGIN_NAME}: {error}")
