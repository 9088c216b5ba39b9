"""`skyarm.compile(path)`: a spec's generated kernels as an extension module built on this
machine, cached by spec hash, skyarm version, rustc version and the installed package's build
(a second call imports the cached module). The module is skyarm-python-core over that one model, so its Model works
with the Controller, experiment and montecarlo as a compiled-in one does (docs/python.md)."""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import shutil
import subprocess
import sys
from typing import Optional

from . import _native

# The extension modules compile() imported, by their Model type: skyarm.Controller and the
# studies call the module that owns a model.
_modules: dict = {}

_PROFILE = """
[profile.release]
debug = false
[profile.release.package.skyarm-codegen]
opt-level = 3
[profile.release.package.skyarm-spec]
opt-level = 3
[profile.release.package.prettyplease]
opt-level = 3
[profile.release.package.syn]
opt-level = 3
[profile.release.package.proc-macro2]
opt-level = 3
"""


def _toolchain() -> str:
    cargo, rustc = shutil.which("cargo"), shutil.which("rustc")
    if cargo is None or rustc is None:
        raise RuntimeError(
            "skyarm.compile needs a Rust toolchain (cargo and rustc on PATH; https://rustup.rs); "
            "skyarm.load(path) evaluates the same spec by the numeric reference without one"
        )
    return subprocess.run([rustc, "-V"], check=True, capture_output=True, text=True).stdout.strip()


def _source_dir() -> str:
    source = os.environ.get("SKYARM_SOURCE") or os.path.normpath(_native.SOURCE_DIR)
    if not os.path.isfile(os.path.join(source, "python", "core", "Cargo.toml")):
        raise RuntimeError(
            f"skyarm.compile builds against skyarm's sources, not found at {source} (where this package was built); "
            "set SKYARM_SOURCE to a checkout of skyarm"
        )
    return source


def _cache_dir(cache_dir: Optional[str]) -> str:
    if cache_dir:
        return cache_dir
    if os.environ.get("SKYARM_CACHE"):
        return os.environ["SKYARM_CACHE"]
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "skyarm")


def _stage_spec(path: str, urdf: Optional[str], models: str) -> str:
    """The spec (and the URDF it refers to, at the same relative place) alone in a models
    directory, as the build reads every spec of one; returns the directory."""
    spec_dir = os.path.dirname(os.path.abspath(path))
    depth = 0
    relative = None
    if urdf is not None:
        relative = os.path.relpath(os.path.abspath(os.path.join(spec_dir, urdf)), spec_dir)
        depth = len([p for p in relative.split(os.sep) if p == ".."])
    # Nest the directory as deep as the URDF's path climbs, so that it resolves the same.
    target = os.path.join(models, *(["d"] * depth))
    if os.path.exists(models):
        shutil.rmtree(models)
    os.makedirs(target)
    shutil.copy2(path, os.path.join(target, os.path.basename(path)))
    if relative is not None:
        destination = os.path.normpath(os.path.join(target, relative))
        os.makedirs(os.path.dirname(destination), exist_ok=True)
        shutil.copy2(os.path.join(spec_dir, urdf), destination)
    return target


def compile(path: str, *, cache_dir: Optional[str] = None, verbose: bool = False):  # noqa: A001
    """The spec at `path` compiled into generated kernels: a Model like a compiled-in one
    (f64 and f32 kernels, batched, derivative kernels where the spec asks, the controller, the
    studies). The first call runs the generator and cargo (minutes on a fresh cache); later
    calls with the same spec, skyarm and rustc import the cached module."""
    path = os.fspath(path)
    reference = _native.load(path)  # a broken spec raises SpecError before any build
    facts = _native.check(path)
    rustc = _toolchain()
    # The installed package's own build too (its extension file's size and time): a module
    # built against other bindings' sources is not reused.
    native = os.stat(_native.__file__)
    key_text = f"{reference.spec_hash:016x}/{_native.SKYARM_VERSION}/{rustc}/{native.st_size}/{native.st_mtime_ns}"
    key = hashlib.sha256(key_text.encode()).hexdigest()[:16]
    module_name = f"skyarm_model_{key}"
    root = _cache_dir(cache_dir)
    home = os.path.join(root, "models", f"{reference.name}-{key}")
    suffix = ".pyd" if sys.platform == "win32" else ".abi3.so"
    library = os.path.join(home, module_name + suffix)
    if not os.path.isfile(library):
        target = os.environ.get("SKYARM_COMPILE_TARGET") or os.path.join(root, "target")
        _build(path, facts.get("urdf"), module_name, home, library, target, verbose)
    return _import(module_name, library, reference.name)


def _build(path, urdf, module_name, home, library, target, verbose) -> None:
    source = _source_dir()
    crate = os.path.join(home, "crate")
    os.makedirs(os.path.join(crate, "src"), exist_ok=True)
    models = _stage_spec(path, urdf, os.path.join(home, "spec"))
    empty = os.path.join(home, "no-study-models")
    os.makedirs(empty, exist_ok=True)
    q = lambda *p: os.path.join(source, *p).replace("\\", "/")  # noqa: E731
    with open(os.path.join(crate, "Cargo.toml"), "w") as f:
        f.write(
            f"""[package]
name = "{module_name.replace('_', '-')}"
version = "0.1.0"
edition = "2024"
publish = false

[lib]
name = "{module_name}"
crate-type = ["cdylib"]
path = "src/lib.rs"

[dependencies]
pyo3 = {{ version = "0.27", features = ["abi3-py310", "multiple-pymethods", "extension-module"] }}
skyarm-python-core = {{ path = "{q('python', 'core')}" }}
skyarm-sim = {{ path = "{q('sim')}" }}
skyarm-generated = {{ path = "{q('generated')}", features = ["batched"] }}

[workspace]
{_PROFILE}"""
        )
    with open(os.path.join(crate, "src", "lib.rs"), "w") as f:
        f.write(
            f"""//! One spec's kernels for Python, written by skyarm.compile.
use pyo3::prelude::*;

#[pymodule]
fn {module_name}(module: &Bound<'_, PyModule>) -> PyResult<()> {{
    skyarm_sim::install_compiled_models!(skyarm_generated);
    skyarm_python_core::register(module)
}}
"""
        )
    lock = os.path.join(source, "python", "Cargo.lock")
    if os.path.isfile(lock):
        shutil.copy2(lock, os.path.join(crate, "Cargo.lock"))
    env = dict(os.environ, CARGO_TARGET_DIR=target, SKYARM_MODELS=models, SKYARM_STUDY_MODELS=empty)
    command = ["cargo", "build", "--release", "--manifest-path", os.path.join(crate, "Cargo.toml")]
    result = subprocess.run(command, env=env, stdout=None if verbose else subprocess.PIPE, stderr=None if verbose else subprocess.STDOUT, text=True)
    if result.returncode != 0:
        tail = "" if verbose else "\n".join(result.stdout.splitlines()[-40:])
        raise RuntimeError(f"skyarm.compile({path!r}): cargo failed (exit {result.returncode})\n{tail}")
    names = {"linux": f"lib{module_name}.so", "darwin": f"lib{module_name}.dylib", "win32": f"{module_name}.dll"}
    built = os.path.join(target, "release", names.get(sys.platform, f"lib{module_name}.so"))
    staging = library + ".part"
    shutil.copy2(built, staging)
    os.replace(staging, library)


def _import(module_name: str, library: str, name: str):
    module = sys.modules.get(module_name)
    if module is None:
        loader = importlib.machinery.ExtensionFileLoader(module_name, library)
        spec = importlib.util.spec_from_file_location(module_name, library, loader=loader)
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
        sys.modules[module_name] = module
    model = module.Model(name)
    _modules[type(model)] = module
    return model
