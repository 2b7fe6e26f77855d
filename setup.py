"""Build the C++ step loops (``pinsusp.native._native``), compiled once per source and Pinocchio.

Headers: Pinocchio's and Boost's from the ``libpinocchio``/``cmeel-boost`` wheels, Eigen's from
``cmeel-eigen`` (build requirements in pyproject.toml), found under ``cmeel.prefix/include``.

Linking: the Pinocchio algorithms are not compiled here.  With
``PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION`` the headers declare them ``extern`` and the calls
resolve to the explicit instantiations in ``libpinocchio_default.so``.  pip builds in a
temporary environment, so the extension is linked by soname only (``-l:libpinocchio_default.so``,
no rpath): at run time it binds to the copy that ``import pinocchio`` has already loaded
(pinsusp.native imports pinocchio first).  The soname carries no version, so the Pinocchio
version of the headers is compiled in (``_native.PINOCCHIO_VERSION``) and pinsusp.native falls
back to the Python loops, with a one-line warning, when another Pinocchio is installed.

Compiled once: the translation units compile in parallel (pybind11's ParallelCompile; set
``NPY_NUM_BUILD_JOBS`` to change the job count), into ``build/native-<key>/`` under the checkout,
where ``<key>`` hashes the C++ sources, the compiler flags, the Pinocchio version and the Python
ABI.  A later install (e.g. ``pip install -e '.[test]'`` after ``pip install -e .``) with the same
key copies the extension from there instead of compiling it again.

The extension is optional: where it cannot be built, pip still installs pinsusp and the Python
loops run (``pinsusp info`` says so).  ``PINSUSP_REQUIRE_NATIVE=1`` makes a failed build fail the
install (CI sets it).
"""

import hashlib
import os
import re
import shutil
import sys
import sysconfig
from pathlib import Path

from pybind11.setup_helpers import ParallelCompile, Pybind11Extension, build_ext, naive_recompile
from setuptools import setup

ROOT = Path(__file__).resolve().parent
NATIVE = Path("pinsusp") / "native"
SOURCES = [
    "model.cpp",
    "configuration.cpp",
    "actuator.cpp",
    "sweep.cpp",
    "axle_sweep.cpp",
    "vehicle.cpp",
    "bindings.cpp",
]
LIBRARY = "libpinocchio_default.so"
REQUIRE = os.environ.get("PINSUSP_REQUIRE_NATIVE", "") == "1"


def _say(msg: str) -> None:
    print(f"pinsusp: {msg}", file=sys.stderr, flush=True)


def _cmeel_prefixes() -> list[Path]:
    """The cmeel.prefix folders on sys.path (the build environment's first)."""
    found = []
    for entry in sys.path:
        prefix = Path(entry or ".") / "cmeel.prefix"
        if (prefix / "include").is_dir() and prefix not in found:
            found.append(prefix)
    return found


def _locate() -> tuple[list[str], list[str], str]:
    """(include dirs, link args, Pinocchio version of the headers), or empty on failure."""
    prefixes = _cmeel_prefixes()
    heads = [p for p in prefixes if (p / "include" / "pinocchio" / "config.hpp").is_file()]
    eigen = [p / "include" / "eigen3" for p in prefixes
             if (p / "include" / "eigen3" / "Eigen").is_dir()]  # fmt: skip
    libs = [p / "lib" for p in prefixes if (p / "lib" / LIBRARY).is_file()]
    if not heads or not eigen or not libs:
        _say(f"Pinocchio headers, Eigen headers or {LIBRARY} not found under cmeel.prefix; "
             "the C++ step loops will not be built")  # fmt: skip
        return [], [], ""
    config = (heads[0] / "include" / "pinocchio" / "config.hpp").read_text()
    version = re.search(r'#\s*define\s+PINOCCHIO_VERSION\s+"([^"]+)"', config)
    includes = [str(heads[0] / "include"), *(str(p / "include") for p in prefixes), str(eigen[0])]
    lib = libs[0]
    # by soname only: no rpath into the (temporary) build environment
    link = [f"-L{lib}", f"-Wl,-rpath-link,{lib}", f"-l:{LIBRARY}"]
    return includes, link, version.group(1) if version else "unknown"


INCLUDES, LINK, PINOCCHIO_VERSION = _locate()
MACROS = [
    ("NDEBUG", None),
    ("PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", None),
    # Pinocchio's own interface definitions (its CMake config)
    ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
    ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
    ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
    ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
]
FLAGS = ["-O3", "-g0", "-Wno-deprecated-declarations"]


def _key() -> str:
    """Hash of what the extension depends on: sources, flags, Pinocchio, Python, pybind11."""
    import pybind11

    h = hashlib.sha256()
    for path in sorted((ROOT / NATIVE).glob("*.[ch]pp")) + sorted((ROOT / NATIVE).glob("*.h")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    for part in (MACROS, FLAGS, LINK[-1:], PINOCCHIO_VERSION, pybind11.__version__,
                 sysconfig.get_config_var("EXT_SUFFIX"), os.environ.get("CXX", ""),
                 os.environ.get("CC", ""), os.environ.get("CFLAGS", ""),
                 os.environ.get("CXXFLAGS", "")):  # fmt: skip
        h.update(repr(part).encode() + b"\0")
    return h.hexdigest()[:16]


class CachedBuildExt(build_ext):
    """build_ext that compiles into build/native-<key>/ and reuses what is already there."""

    def build_extension(self, ext):  # noqa: D102
        target = Path(self.get_ext_fullpath(ext.name))
        cache = ROOT / "build" / f"native-{_key()}"
        cached = cache / target.name
        if cached.is_file():
            _say(f"reusing the C++ step loops compiled in {cache.relative_to(ROOT)}")
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy(cached, target)  # now-dated: copied over any older in-place copy
            return
        try:
            cache.mkdir(parents=True, exist_ok=True)
        except OSError:  # read-only checkout: build in the temporary folder, no cache
            super().build_extension(ext)
            return
        _say(f"compiling the C++ step loops (Pinocchio {PINOCCHIO_VERSION}) in "
             f"{cache.relative_to(ROOT)}")  # fmt: skip
        # force: an extension already at the target (e.g. copied from another checkout) is
        # newer than the sources but was not built from them; never cache it under this key
        old = self.build_temp, self.force, self.compiler.force
        self.build_temp, self.force, self.compiler.force = str(cache / "obj"), True, True
        try:
            super().build_extension(ext)
        finally:
            self.build_temp, self.force, self.compiler.force = old
        partial = cached.with_suffix(".partial")
        shutil.copy2(target, partial)
        partial.replace(cached)  # only a complete build is ever reused
        os.utime(target)  # newer than any in-place copy, which setuptools then replaces
        _prune(cache.parent, keep=4)


def _prune(build: Path, keep: int) -> None:
    """Remove all but the `keep` most recent native-<key> folders (about 2 MB each)."""
    folders = sorted(build.glob("native-*"), key=lambda p: p.stat().st_mtime, reverse=True)
    for old in folders[keep:]:
        shutil.rmtree(old, ignore_errors=True)


# objects are reused only inside one key's folder, where the sources are the same bytes
ParallelCompile("NPY_NUM_BUILD_JOBS", needs_recompile=naive_recompile).install()

setup(
    ext_modules=[
        Pybind11Extension(
            "pinsusp.native._native",
            [str(NATIVE / s) for s in SOURCES],
            include_dirs=INCLUDES,
            cxx_std=17,
            define_macros=MACROS,
            extra_compile_args=FLAGS,
            extra_link_args=LINK,
            depends=[str(p.relative_to(ROOT)) for p in sorted((ROOT / NATIVE).glob("*.hpp"))],
            # without a compiler the install still succeeds and the Python loops run
            # (pinsusp info says so); PINSUSP_REQUIRE_NATIVE=1 makes that a failure
            optional=not REQUIRE,
        )
    ],
    cmdclass={"build_ext": CachedBuildExt},
)
