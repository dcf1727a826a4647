"""The check harness shared by the plugin's Python test scripts: each `@check` function runs
at once and prints `ok NAME` or `FAIL NAME: why` (with the traceback); `finish()` prints
`N passed, N failed` as the last line and exits non-zero if anything failed."""

import sys
import traceback

RESULTS = []


def check(fn):
    try:
        fn()
        RESULTS.append((fn.__name__, None))
        print(f"ok {fn.__name__}", flush=True)
    except Exception as e:  # noqa: BLE001 - every failure is reported by name
        RESULTS.append((fn.__name__, e))
        print(f"FAIL {fn.__name__}: {e}", flush=True)
        traceback.print_exc()
    return fn


def finish():
    passed = sum(1 for _, e in RESULTS if e is None)
    failed = len(RESULTS) - passed
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


# MuJoCo 3.17.0's length ranges of the arm's muscles (crates/mujoco-muscles/models/
# arm.xml, computed by its mj_setLengthRange). MuJoCo 4.2.0's computation does not
# converge on this model ("Lengthrange computation did not converge in actuator 1":
# it finds 0.1446 for shoulder_extensor, below the 0.1512 its joint ranges allow; the
# tendon lengths themselves are the same in both releases), so on 4.x the tests write
# these ranges into the MJCF (MuJoCo then uses them as given) and both releases run the
# same muscles. On 3.17 they are what it computes by itself, and are left to it.
ARM_LENGTHRANGE_3_17 = {
    "shoulder_flexor": (0.07230840596241007, 0.19993202914098762),
    "shoulder_extensor": (0.15115444018353424, 0.2282939384694433),
    "elbow_flexor": (0.04492359283097377, 0.16022110180804652),
    "elbow_extensor": (0.1601987555914725, 0.2090974243621504),
    "biarticular_flexor": (0.19446476482887265, 0.4700347141390889),
    "biarticular_extensor": (0.4200788119549319, 0.5472693163079476),
}


def mujoco_major():
    import mujoco
    return int(mujoco.__version__.split(".")[0])


def arm_mjcf(path):
    """The MJCF at `path` (the 2.2 arm model or a copy) for MuJoCo 3 and 4: without its
    <size> memory attributes (2.2's), and on 4.x with 3.17's length ranges."""
    import re
    xml = re.sub(r"<size[^>]*/>", "", open(path).read())
    if mujoco_major() >= 4:
        for name, (lo, hi) in ARM_LENGTHRANGE_3_17.items():
            if "lengthrange=" not in xml.split(f'<muscle name="{name}"', 1)[-1].split(">", 1)[0]:
                xml = xml.replace(f'<muscle name="{name}"',
                                  f'<muscle name="{name}" lengthrange="{lo!r} {hi!r}"', 1)
    return xml
