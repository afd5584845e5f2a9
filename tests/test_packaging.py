"""quatspec installed as a user installs it.

- The wheel `pip wheel .` builds (scikit-build-core + CMakeLists.txt) is a platform wheel
  carrying libquatspec.so, py.typed, the stubs and the license; installed into a fresh
  virtual environment that sees nothing of this repository, `import quatspec` from another
  directory runs the compiled kernels.  Without a C compiler the wheel still builds, warns,
  and runs the pure-NumPy code.
- The wheel installs nothing but `quatspec` (verify and its vectors are quatspec.conformance,
  the spec and the generator are in quatspec/_source); the README's first screens
  (Python, C, CasADi, verify, your own functions) run as written from it, outside the
  repository, and print what they show; docs/your-own-functions.md runs from its
  `[generator]` extra.
- `make install PREFIX=...` and `cmake --install` give a prefix that a CMake consumer
  (find_package(quatspec)) and a pkg-config consumer build and run against, shared and
  static, with a versioned SONAME.

The wheel and the prefixes are built once per session and shared by the tests; the wheel
and the CMake build (each a compile of both C targets, at -O3 and at -O0) start in the background when
this module is collected (tests/_cbuild.py).  The wheel build reuses build/wheel/
(scikit-build-core's build-dir), so a second session recompiles only what changed.  The fresh environments get NumPy by a link to the one running the tests,
so nothing is downloaded.
"""

import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import _cbuild
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
CONSUMER = ROOT / "tests" / "consumer"
VERSION = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
MAJOR, MINOR, _ = VERSION.split(".")
SOVERSION = f"0.{MINOR}" if MAJOR == "0" else MAJOR
TARGETS = json.loads((ROOT / "generated" / "targets.json").read_text())["targets"]
C_LIBRARIES = [t["c_build"]["library"] for t in TARGETS if t["c_build"]]
GROUPS = sorted(p.stem for p in (ROOT / "generated/python/quatspec").glob("*.pyi"))


def run(cmd, cwd=ROOT, env=None, **kw):
    """Run ``cmd``; on failure the assertion shows its output."""
    res = _cbuild.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, **kw)
    assert res.returncode == 0, (
        f"{' '.join(map(str, cmd))} failed ({res.returncode}):\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    )
    return res


def clean_env(**extra):
    """The environment minus everything that could point quatspec at this repository."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("QUATSPEC_", "PYTHON", "VIRTUAL_ENV"))}
    env.update(extra)
    return env


def build_wheel(out: Path, *options, env=None):
    cmd = [sys.executable, "-m", "pip", "wheel", ".", "--no-build-isolation", "--no-deps", "-v", "-w", out]
    return run(cmd + list(options), env=env)


def fresh_venv(path: Path) -> Path:
    """A virtual environment with nothing in it but NumPy (linked from the running one)."""
    run([sys.executable, "-m", "venv", "--without-pip", path])
    python = path / "bin" / "python"
    site = Path(run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip())
    here = Path(np.__file__).resolve().parent.parent
    for entry in here.iterdir():
        if entry.name == "numpy" or entry.name.startswith(("numpy-", "numpy.libs")):
            (site / entry.name).symlink_to(entry)
    return python


def pip_install(python: Path, wheel: Path):
    # --no-index: NumPy must be found installed, from the wheel's own Requires-Dist
    run([sys.executable, "-m", "pip", "--python", python, "install", "--quiet", "--no-index", wheel])


def in_fresh_python(python: Path, code: str, tmp: Path, **env):
    elsewhere = tmp / "elsewhere"
    elsewhere.mkdir(exist_ok=True)
    return run([python, "-c", code], cwd=elsewhere, env=clean_env(**env))


# --------------------------------------------------------------------------- the wheel
def _build_the_wheel():
    out = _cbuild.directory() / "wheel"
    build_wheel(out)
    (found,) = out.glob("quatspec-*.whl")
    return found


def _cmake_install():
    base = _cbuild.directory() / "cmake-install"
    # no build type (no -O): what this prefix is checked for is its layout and its consumers;
    # the wheel is the Release build, and passes every vector
    run(["cmake", "-S", ROOT, "-B", base / "build", "-DCMAKE_BUILD_TYPE=", "-DCMAKE_INSTALL_LIBDIR=lib"])
    run(["cmake", "--build", base / "build", "--parallel", "2"])
    run(["cmake", "--install", base / "build", "--prefix", base / "prefix"])
    return base / "prefix"


WHEEL = _cbuild.job("wheel", _build_the_wheel)
CMAKE_PREFIX = _cbuild.job("cmake install", _cmake_install)
PREFETCH = [WHEEL, CMAKE_PREFIX]


@pytest.fixture(scope="session")
def wheel():
    return WHEEL.get()


@pytest.fixture(scope="session")
def installed(wheel, tmp_path_factory):
    """The Python of a fresh virtual environment with the wheel installed."""
    python = fresh_venv(tmp_path_factory.mktemp("venv") / "env")
    pip_install(python, wheel)
    return python


def test_wheel_is_a_platform_wheel_with_the_library_stubs_and_license(wheel):
    assert wheel.name.startswith(f"quatspec-{VERSION}-py3-none-"), wheel.name
    assert not wheel.name.endswith("-any.whl"), "a pure-Python wheel carries no compiled kernels"
    names = set(zipfile.ZipFile(wheel).namelist())
    for lib in C_LIBRARIES:
        assert f"quatspec/lib{lib}.so" in names
    assert "quatspec/py.typed" in names
    assert {f"quatspec/{g}.pyi" for g in GROUPS} <= names and len(GROUPS) >= 8
    assert "quatspec/casadi/__init__.py" in names
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
    # verify's vectors: the JSON of both precisions with their indexes, and nothing else (the
    # hex-float text mirrors are the C runner's, made at build time and not shipped)
    vectors = {n for n in names if n.startswith("quatspec/conformance/vectors/")}
    assert {"quatspec/conformance/vectors/index.json", "quatspec/conformance/vectors/float32/index.json"} <= vectors
    assert {"quatspec/conformance/vectors/slerp.json", "quatspec/conformance/vectors/float32/slerp.json"} <= vectors
    assert not [n for n in vectors if not n.endswith(".json")], sorted(vectors)[:5]
    meta = zipfile.ZipFile(wheel).read(f"quatspec-{VERSION}.dist-info/METADATA").decode()
    assert f"quatspec-{VERSION}.dist-info/licenses/LICENSE" in names
    assert "License-Expression: MIT" in meta
    assert re.search(r"^Requires-Dist: numpy", meta, re.M)
    assert "Classifier: Typing :: Typed" in meta
    assert "# quatspec" in meta  # the README is the long description


def test_installed_wheel_runs_the_compiled_kernels_from_any_directory(installed, tmp_path):
    code = """
import os, numpy as np, quatspec, quatspec._native as native
lib = native.library()
assert lib is not None, "no compiled library loaded"
pkg = os.path.dirname(quatspec.__file__)
assert os.path.samefile(lib._name, os.path.join(pkg, "libquatspec.so")), lib._name
assert "site-packages" in pkg, pkg
if hasattr(quatspec, "backend"):
    assert quatspec.backend().name == "compiled", quatspec.backend()
# Rz90 (x) Rx90 takes y to z (multiply(q, p) applies p first)
h = np.sqrt(0.5)
v = quatspec.rotate(quatspec.multiply([h, 0, 0, h], [h, h, 0, 0]), [0.0, 1.0, 0.0])
assert np.allclose(v, [0, 0, 1], rtol=0, atol=1e-15), v
print(quatspec.__version__)
"""
    assert in_fresh_python(installed, code, tmp_path).stdout.strip() == VERSION


def test_installed_wheel_has_stubs_type_checkers_read(installed, tmp_path):
    """The stubs reach a type checker from the installed package (mypy from this venv,
    pointed at the fresh environment's interpreter)."""
    probe = tmp_path / "probe.py"
    probe.write_text(
        "import quatspec\n"
        "reveal_type(quatspec.log([1.0, 0, 0, 0]))\n"
        "reveal_type(quatspec.to_axis_angle_with_jacobians([1.0, 0, 0, 0]))\n"
        "quatspec.rotate([1.0, 0, 0, 0])\n"
    )
    res = subprocess.run(
        [sys.executable, "-m", "mypy", "--python-executable", str(installed), "--no-incremental", str(probe)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=clean_env(),
    )
    out = res.stdout
    assert 'Revealed type is "numpy.ndarray[' in out and "float64" in out, out
    # to_axis_angle_with_jacobians: axis, angle, d_q
    (line3,) = [ln for ln in out.splitlines() if ln.startswith("probe.py:3:")]
    assert 'Revealed type is "tuple[numpy.ndarray' in line3 and line3.count("numpy.ndarray") == 3, out
    assert 'Missing positional argument "v" in call to "rotate"' in out, out


def test_wheel_without_a_c_compiler_warns_and_runs_pure_numpy(tmp_path):
    out = tmp_path / "wheel"
    res = build_wheel(out, "-C", f"build-dir={tmp_path / 'build'}", env=dict(os.environ, CC="/nonexistent/cc"))
    assert "no C compiler found: this wheel carries the pure-NumPy code only" in res.stdout + res.stderr
    (whl,) = out.glob("quatspec-*.whl")
    assert not [n for n in zipfile.ZipFile(whl).namelist() if n.endswith(".so")]
    python = fresh_venv(tmp_path / "env")
    pip_install(python, whl)
    code = """
import quatspec, quatspec._native as native
assert native.library() is None
if hasattr(quatspec, "backend"):
    assert quatspec.backend().name == "pure-numpy", quatspec.backend()
print(quatspec.log([0.0, 0.0, 0.0, 1.0])[3])
"""
    assert float(in_fresh_python(python, code, tmp_path).stdout) == np.pi / 2


# ---------------------------------------------------------------------- the C package
@pytest.fixture(scope="session")
def make_prefix(tmp_path_factory):
    prefix = tmp_path_factory.mktemp("make-install") / "prefix"
    run(["make", "--no-print-directory", "install", f"PREFIX={prefix}"])
    return prefix


@pytest.fixture(scope="session")
def cmake_prefix():
    return CMAKE_PREFIX.get()


@pytest.fixture(params=["make-install", "cmake-install"])
def prefix(request):
    return request.getfixturevalue("make_prefix" if request.param == "make-install" else "cmake_prefix")


def soname(path: Path) -> str:
    dyn = run(["readelf", "-d", path]).stdout
    m = re.search(r"\(SONAME\)\s+Library soname: \[(.+?)\]", dyn)
    return m.group(1) if m else ""


def needed(path: Path) -> list:
    return re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", run(["readelf", "-d", path]).stdout)


def test_prefix_holds_every_c_target_versioned(prefix):
    assert C_LIBRARIES, "no C target described in generated/targets.json"
    for t in TARGETS:
        if not t["c_build"]:
            continue
        lib = t["c_build"]["library"]
        real = prefix / "lib" / f"lib{lib}.so.{VERSION}"
        assert real.is_file() and not real.is_symlink()
        assert soname(real) == f"lib{lib}.so.{SOVERSION}"
        assert (prefix / "lib" / f"lib{lib}.so.{SOVERSION}").resolve() == real.resolve()
        assert (prefix / "lib" / f"lib{lib}.so").resolve() == real.resolve()
        assert (prefix / "lib" / f"lib{lib}.a").is_file()
        for h in t["c_build"]["headers"]:
            assert (prefix / "include" / Path(h).name).read_text() == (ROOT / h).read_text()
        pc = (prefix / "lib" / "pkgconfig" / f"{lib}.pc").read_text()
        assert f"Version: {VERSION}" in pc and f"-l{lib}" in pc
    assert (prefix / "lib" / "cmake" / "quatspec" / "quatspecConfig.cmake").is_file()
    assert (prefix / "lib" / "cmake" / "quatspec" / "quatspecConfigVersion.cmake").is_file()


def test_cmake_consumer_builds_and_runs(prefix, tmp_path):
    build = tmp_path / "consumer"
    run(
        [
            "cmake", "-S", CONSUMER, "-B", build, f"-DCMAKE_PREFIX_PATH={prefix}",
            f"-DQUATSPEC_EXPECTED_VERSION={VERSION}",
        ]
    )  # fmt: skip
    run(["cmake", "--build", build])
    for exe in ("consumer", "consumer_static"):
        out = run([build / exe], env=clean_env()).stdout
        assert out.strip().endswith("consumer: ok"), out
    assert f"libquatspec.so.{SOVERSION}" in needed(build / "consumer")
    assert not [n for n in needed(build / "consumer_static") if n.startswith("libquatspec")]


def test_cmake_consumer_is_refused_an_incompatible_version(prefix, tmp_path):
    """The version file: a request for another ABI version must not find this package."""
    other = f"{int(MAJOR) + 1}.0.0"
    res = subprocess.run(
        [
            "cmake", "-S", CONSUMER, "-B", tmp_path / "b", f"-DCMAKE_PREFIX_PATH={prefix}",
            f"-DQUATSPEC_EXPECTED_VERSION={other}",
        ],
        capture_output=True,
        text=True,
    )  # fmt: skip
    assert res.returncode != 0
    assert "quatspec" in res.stderr and VERSION in res.stderr, res.stderr


def test_pkg_config_consumer_builds_and_runs(prefix, tmp_path):
    env = clean_env(PKG_CONFIG_PATH=str(prefix / "lib" / "pkgconfig"))
    flags = run(["pkg-config", "--cflags", "--libs", "quatspec"], env=env).stdout.split()
    libdir = run(["pkg-config", "--variable=libdir", "quatspec"], env=env).stdout.strip()
    assert run(["pkg-config", "--modversion", "quatspec"], env=env).stdout.strip() == VERSION
    exe = tmp_path / "consumer"
    run(
        [
            os.environ.get("CC", "cc"), "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
            CONSUMER / "consumer.c", *flags, f"-Wl,-rpath,{libdir}", "-o", exe,
        ],
        env=env,
    )  # fmt: skip
    out = run([exe], env=clean_env()).stdout
    assert out.strip().endswith("consumer: ok"), out
    assert f"libquatspec.so.{SOVERSION}" in needed(exe)


def test_tools_exist():
    """The C package tests need these; tools/setup.sh installs them on Debian."""
    for tool in ("cmake", "pkg-config", "readelf"):
        assert shutil.which(tool), f"{tool} not found (tools/setup.sh installs it)"


def test_version_has_one_source():
    """pyproject.toml's version is the package's __version__ (the generator writes it)."""
    import quatspec

    assert quatspec.__version__ == VERSION


def test_stubs_state_every_function_with_its_parameters():
    """Each <group>.pyi declares exactly the group's functions, with the runtime parameter names."""
    import ast
    import importlib
    import inspect

    for group in GROUPS:
        module = importlib.import_module(f"quatspec.{group}")
        tree = ast.parse((ROOT / "generated/python/quatspec" / f"{group}.pyi").read_text())
        stubbed = {f.name: [a.arg for a in f.args.args] for f in tree.body if isinstance(f, ast.FunctionDef)}
        assert sorted(stubbed) == sorted(module.__all__), group
        for name, params in stubbed.items():
            assert params == list(inspect.signature(getattr(module, name)).parameters), f"{group}.{name}"


def test_the_library_in_the_wheel_passes_every_vector(wheel, tmp_path):
    """CMake compiles with its own flags (Release: -O3, -ffp-contract=off; the installed C
    package is linked from the same objects): the wheel's library passes the whole vector
    set through the C ABI, values and Jacobians, as build/c/libquatspec.so does."""
    from conformance.adapters import CLibrary
    from conformance.runner import check_op
    from conformance.vector_io import op_names

    lib = tmp_path / "libquatspec.so"
    lib.write_bytes(zipfile.ZipFile(wheel).read("quatspec/libquatspec.so"))
    impl = CLibrary(lib)
    results = [check_op(impl, name) for name in op_names()]
    assert len(results) >= 40 and sum(r.total for r in results) > 9000
    failed = [(r.op, r.failures[:1]) for r in results if not r.ok]
    assert not failed, failed


# ------------------------------------------------------ the wheel's names: only `quatspec`
def test_wheel_adds_no_top_level_name_but_quatspec(wheel):
    """Everything the wheel installs is under `quatspec` (or a `_`-private name): verify and
    its vectors as quatspec.conformance, the spec and the generator in quatspec/_source; no
    .data tree that would install elsewhere; the JSON vectors only (the .txt mirrors serve
    the repository's C runner)."""
    names = zipfile.ZipFile(wheel).namelist()
    top = {n.split("/")[0] for n in names} - {f"quatspec-{VERSION}.dist-info"}
    assert {t for t in top if not t.startswith("_")} == {"quatspec"}, sorted(top)
    assert "quatspec/conformance/verify/__main__.py" in names and "quatspec/_commands.py" in names
    for source in ("spec/__init__.py", "spec/user.py", "generator/__main__.py", "pyproject.toml"):
        assert f"quatspec/_source/{source}" in names, source
    vectors = [n for n in names if n.startswith("quatspec/conformance/vectors/")]
    assert "quatspec/conformance/vectors/index.json" in vectors and len(vectors) > 100
    assert not [n for n in vectors if n.endswith(".txt")]
    scripts = zipfile.ZipFile(wheel).read(f"quatspec-{VERSION}.dist-info/entry_points.txt").decode()
    assert "quatspec-verify = quatspec.conformance.verify:main" in scripts
    assert "quatspec-generate = quatspec._commands:generate" in scripts
    assert "quatspec-vectors = quatspec._commands:vectors" in scripts


def test_installed_wheel_adds_only_quatspec_to_site_packages(installed, tmp_path):
    """What pip put into the fresh environment's site-packages, besides the linked NumPy: the
    package and its metadata; `import conformance` finds nothing, and verify runs from the
    installed command (its worker process included: --python-module)."""
    site = Path(run([installed, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip())
    added = {p.name for p in site.iterdir() if not p.is_symlink()}
    assert added == {"quatspec", f"quatspec-{VERSION}.dist-info"}, sorted(added)
    code = (
        "import importlib.util as u; print(u.find_spec('conformance'), u.find_spec('spec'), u.find_spec('generator'))"
    )
    assert in_fresh_python(installed, code, tmp_path).stdout.split() == ["None", "None", "None"]
    verify = installed.parent / "quatspec-verify"
    res = run([verify, "--python-module", "quatspec", "--op", "multiply", "--op", "log"], cwd=tmp_path, env=clean_env())
    assert "2 pass, 0 fail" in res.stdout, res.stdout[-2000:]


# ------------------------------------- the README's first screens, from the installed wheel
README = ROOT / "README.md"
# the README but its contributors' section (`make`, `make test`: tests/test_make.py)
FIRST_SCREENS = re.sub(r"\n## Working on quatspec\n.*?(?=\n## )", "", README.read_text(), flags=re.S)
BLOCK = re.compile(r"^```(\w+)\n(.*?)^```\n", re.S | re.M)
# the one prefix and build folder the README's C example names, and the test's stand-ins
README_PREFIX, README_BUILD = "/opt/quatspec", "build/cmake"


def readme_blocks():
    """The fenced blocks of the README but "Working on quatspec", in order: (language, text,
    the prose just before it)."""
    out, end = [], 0
    for m in BLOCK.finditer(FIRST_SCREENS):
        out.append((m.group(1), m.group(2), FIRST_SCREENS[end : m.start()]))
        end = m.end()
    return out


def _readme_c_install():
    """The README's CMake install block as written, run in the repository (its `-S .`), with
    the build folder and the prefix in this session's directory."""
    (block,) = [text for lang, text, _ in readme_blocks() if lang == "sh" and "cmake -S ." in text]
    base = _cbuild.directory() / "readme-cmake"
    script = block.replace(README_BUILD, str(base / "build")).replace(README_PREFIX, str(base / "prefix"))
    run(["bash", "-euo", "pipefail", "-c", script], cwd=ROOT)
    return base / "prefix"


README_C_INSTALL = _cbuild.job("README's cmake install", _readme_c_install)
PREFETCH.append(README_C_INSTALL)


def _link_distribution(name: str, site: Path, bindir: Path, done: set):
    """Make the running environment's installed distribution ``name`` (and what it requires)
    importable in a fresh one, by links: the test installs nothing from an index."""
    from importlib import metadata

    from packaging.requirements import Requirement

    dist = metadata.distribution(name)
    key = dist.metadata["Name"].lower()
    if key in done:
        return
    done.add(key)
    base = Path(str(dist.locate_file("")))
    for f in dist.files or ():
        parts = Path(f).parts
        if parts[0] == "..":  # a command: <prefix>/bin/<name> (ruff's binary, for one)
            src = (base / f).resolve()
            dst = bindir / src.name
        else:
            src, dst = base / parts[0], site / parts[0]
        if src.parent.name != "__pycache__" and not (dst.exists() or dst.is_symlink()):
            dst.symlink_to(src)
    for req in dist.requires or ():
        r = Requirement(req)
        if r.marker is None or r.marker.evaluate({"extra": ""}):
            _link_distribution(r.name, site, bindir, done)


class UserEnvironment:
    """A fresh virtual environment and an empty folder outside the repository, where the
    docs' commands run as a user types them.  `pip install .` / `pip install '.[extra]'`
    install this session's wheel (`pip wheel .` of the same tree) with the extra's
    requirements, and `pip install NAME` a distribution, both from the running environment
    (linked: nothing is downloaded); every other line runs in bash as written."""

    def __init__(self, wheel: Path, root: Path):
        self.wheel = wheel
        self.python = fresh_venv(root / "env")
        self.bin = self.python.parent
        self.site = Path(
            run([self.python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"]).stdout.strip()
        )
        self.work = root / "work"
        self.work.mkdir()
        self.env = clean_env(PATH=f"{self.bin}{os.pathsep}{os.environ['PATH']}", HOME=str(root / "home"))
        self.linked: set = {"numpy"}
        self.installed = False

    def pip_install(self, words):
        for word in words:
            if word == "." or word.startswith(".["):
                extras = re.findall(r"[\w-]+", word[1:])
                meta = zipfile.ZipFile(self.wheel).read(f"quatspec-{VERSION}.dist-info/METADATA").decode()
                for extra in extras:
                    reqs = re.findall(rf"^Requires-Dist: ([\w-]+).*extra == \"{extra}\"", meta, re.M)
                    assert reqs, f"the wheel has no extra {extra!r}"
                    for r in reqs:
                        _link_distribution(r, self.site, self.bin, self.linked)
                target = f"{self.wheel}[{','.join(extras)}]" if extras else str(self.wheel)
                pip = [sys.executable, "-m", "pip", "--python", self.python, "install", "--quiet", "--no-index"]
                run(pip + (["--force-reinstall", "--no-deps"] if self.installed else []) + [target])
                self.installed = True
            else:
                _link_distribution(word, self.site, self.bin, self.linked)

    def sh(self, text: str, **kw) -> subprocess.CompletedProcess:
        lines = []
        for line in text.splitlines():
            if line.startswith("pip install "):
                self.pip_install(shlex.split(line)[2:])
            else:
                lines.append(line)
        return self.bash("\n".join(lines), **kw)

    def bash(self, script: str, cwd=None) -> subprocess.CompletedProcess:
        return subprocess.run(
            ["bash", "-uo", "pipefail", "-c", script],
            cwd=cwd or self.work,
            env=self.env,
            capture_output=True,
            text=True,
        )


def _prints(expected: str, res: subprocess.CompletedProcess, status: int):
    """The command exits with ``status`` and prints the lines shown, in order (others between
    them: the README may show an excerpt)."""
    assert res.returncode == status, f"exit {res.returncode}, not {status}:\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    got = iter(line.rstrip() for line in res.stdout.splitlines())
    for line in expected.strip("\n").splitlines():
        assert any(g == line.rstrip() for g in got), f"{line!r} not printed (in this order):\n{res.stdout[-3000:]}"


def test_readme_first_screens_run_as_written_from_the_installed_wheel(wheel, tmp_path):
    """Every block but those of "Working on quatspec", in order, in an empty folder with only the
    wheel installed (and the walkthrough's spec file, the file the README's generator
    commands name): each ```sh block runs in bash (`cmake -S .` in the repository, through
    the prefetched install; the prefix it names is this session's), each ```c block is the
    file its first line names, each ```python block runs with the environment's Python, and
    each ```text block is what the block before it prints, with the exit status the prose
    before it states (else 0); a block with no output shown must exit 0."""
    assert README_PREFIX in FIRST_SCREENS and "pip install .\n" in FIRST_SCREENS
    user = UserEnvironment(wheel, tmp_path)
    shutil.copy(ROOT / "examples" / "user_spec" / "my_residuals.py", user.work)
    blocks = readme_blocks()
    prefix = last = None
    for i, (lang, text, prose) in enumerate(blocks):
        shown = i + 1 < len(blocks) and blocks[i + 1][0] == "text"
        res = None
        if lang == "sh" and "cmake -S ." in text:
            prefix = README_C_INSTALL.get()
            assert (prefix / "include" / "quatspec.h").is_file()
        elif lang == "sh":
            res = user.sh(text.replace(README_PREFIX, str(prefix)) if prefix else text)
        elif lang == "c":
            name = re.match(r"/\* (\S+\.c) \*/\n", text)
            assert name, f"block {i}: a C block's first line names its file: /* app.c */"
            (user.work / name.group(1)).write_text(text)
        elif lang == "python":
            (user.work / f"readme_{i}.py").write_text(text)
            res = user.bash(f"python readme_{i}.py")
        elif lang == "text":
            assert last is not None, f"block {i}: the output of a block that runs nothing"
            status = re.search(r"exit status (\d+)", prose)
            _prints(text, last, int(status.group(1)) if status else 0)
        else:
            raise AssertionError(f"block {i}: a ```{lang} block this test does not know how to run")
        if res is not None and not shown:
            assert res.returncode == 0, f"block {i} failed:\n{text}\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}"
        last = res
    kinds = [lang for lang, _, _ in blocks]
    # the four examples the landing page promises (Python, C, CasADi, verify), each with what it prints
    assert kinds.count("python") == 2 and kinds.count("c") == 1 and kinds.count("text") == 4, kinds
    assert prefix is not None and "quatspec-verify --adapter" in FIRST_SCREENS
    assert (user.work / "out" / "vectors" / "index.json").is_file()  # the generator commands ran


def test_your_own_functions_runs_from_the_installed_generator_extra(wheel, tmp_path):
    """docs/your-own-functions.md, every ```sh block in order, in an empty folder of a fresh
    environment with `pip install '.[generator,casadi]'` of the wheel and nothing of this
    repository on any path: the spec and the generator come from the wheel."""
    doc = (ROOT / "docs" / "your-own-functions.md").read_text()
    assert "pip install '.[generator]'" in doc
    blocks = re.findall(r"^```sh\n(.*?)^```", doc, re.S | re.M)
    assert len(blocks) >= 5
    user = UserEnvironment(wheel, tmp_path)
    user.pip_install([".[generator,casadi]"])
    where = user.bash("command -v quatspec-generate quatspec-vectors quatspec-verify python")
    assert where.stdout.split() == [
        str(user.bin / c) for c in ("quatspec-generate", "quatspec-vectors", "quatspec-verify", "python")
    ]
    res = user.bash("set -e\n" + "\n".join(blocks))
    assert res.returncode == 0, f"{res.stdout[-3000:]}\n{res.stderr[-3000:]}"
    # four verify runs (C, NumPy, CasADi; the float C at float32), each exiting 0 only if every entry passes
    assert res.stdout.count("2 pass, 0 fail (0 with a defect), 0 not provided") == 4, res.stdout[-2000:]
    assert "NumPy: (2, 3) (2, 3, 4) (2, 3, 3)" in res.stdout
    assert str(ROOT) not in (user.work / "build" / "my_residuals" / "c" / "my_residuals.c").read_text()
    # the generator's cache went to the user's cache folder, not into site-packages
    assert (tmp_path / "home" / ".cache" / "quatspec" / "generator").is_dir()
    assert not (user.site / "quatspec" / "_source" / "build").exists()


def test_c_docs_link_commands_run_as_written(tmp_path):
    """docs/c.md's linking commands (shared with an rpath, LD_LIBRARY_PATH, all static,
    only quatspec static), as written, against the README's CMake install and its app.c;
    and the archive without -lm fails to link, which is why the page says to add it."""
    prefix = README_C_INSTALL.get()
    doc = (ROOT / "docs" / "c.md").read_text()
    (install, *linking) = re.findall(r"^```sh\n(.*?)^```", doc, re.S | re.M)
    assert "cmake --install" in install and len(linking) == 2
    (app,) = [text for lang, text, _ in readme_blocks() if lang == "c"]
    (tmp_path / "app.c").write_text(app)
    env = clean_env()
    for block in linking:
        for line in block.replace(README_PREFIX, str(prefix)).splitlines():
            if line.startswith("export "):
                name, _, value = line[len("export ") :].partition("=")
                env[name] = value
                continue
            runs = line if "./app" in line else f"{line}\n./app"  # each line builds app (set -e): run it
            res = subprocess.run(["bash", "-ec", runs], cwd=tmp_path, env=env, capture_output=True, text=True)
            assert res.returncode == 0 and "to_rotvec: 1e-300" in res.stdout, f"{line}\n{res.stdout}\n{res.stderr}"
            (tmp_path / "app").unlink()
    cc = os.environ.get("CC", "cc")
    res = subprocess.run(
        [cc, "app.c", f"-I{prefix}/include", f"{prefix}/lib/libquatspec.a", "-o", "app"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert res.returncode != 0 and "undefined reference" in res.stderr, res.stderr
