"""netCDF output of a run: probe time series, optional particle snapshots, provenance.

The file is written under a temporary name in the destination folder and renamed into place only
when the run ends (whatever its status), so a reader never sees a half-written file under the
final name. Probe samples are buffered and appended in blocks (synced), so a long run keeps
little in memory. Conventions: CF-1.8, featureType timeSeries, ``time`` the unlimited leading
dimension, units and long_name on every variable.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import shutil
import subprocess
from pathlib import Path

import netCDF4
import numpy as np

from . import __version__
from .probes import INTERPOLATION_NAMES

FLUSH_EVERY = 256


def git_commit() -> str:
    """Commit of the source tree the solver runs from ("unknown" outside a git checkout)."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5)
        if commit.returncode != 0:
            return "unknown"
        dirty = subprocess.run(["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"], capture_output=True, text=True, timeout=5)
        return commit.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


class RunWriter:
    """Streams one run into a netCDF file; ``close(status)`` finalises and renames it."""

    def __init__(self, path, scene, series: dict[str, tuple[str, str]], command: str = "", fields: dict | None = None):
        """``series``: extra scalar time series, name -> (long_name, units); ``fields``: extra
        per-particle snapshot fields of the solver, name -> (dtype, long_name, units)."""
        self.fields = dict(fields or {})
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        self.scene = scene
        self.series = dict(series)
        self._buffer: list[dict] = []
        self._written = 0
        self._snapshots = 0
        self._closed = False
        self.ds = netCDF4.Dataset(self.tmp, "w", format="NETCDF4")
        self._define(command)

    # -- layout ---------------------------------------------------------------------------------
    def _var(self, name, dtype, dims, long_name, units, **attrs):
        v = self.ds.createVariable(name, dtype, dims)
        v.long_name = long_name
        v.units = units
        for k, val in attrs.items():
            setattr(v, k, val)
        return v

    def _define(self, command):
        ds, sc, pr = self.ds, self.scene, self.scene.probes
        ds.Conventions = "CF-1.8"
        ds.featureType = "timeSeries"
        ds.title = f"sphwave {sc.name} ({sc.config.solver})"
        ds.source = f"sphwave solver {__version__}"
        ds.solver_version = __version__
        ds.git_commit = git_commit()
        ds.scene = sc.name
        ds.solver = sc.config.solver
        ds.scene_json = sc.config.to_json()
        ds.command = command
        ds.created = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        ds.n_particles = np.int64(sc.particles.n)
        ds.n_fluid_particles = np.int64(sc.particles.n_fluid)
        ds.dx = sc.dx
        ds.smoothing_length = sc.h
        ds.sound_speed = sc.sound_speed
        ds.status = "running"
        # derived numbers of the scene (paddle stroke, wave frequency, ...), one scalar variable
        # each so that they carry units and a long name like everything else
        for name, (value, units, long_name) in sc.attributes.items():
            v = self._var(name, "f8", (), long_name, units)
            v.assignValue(float(value))

        ds.createDimension("time", None)
        self._var("time", "f8", ("time",), "simulated time since the start of the run", "s", axis="T")
        self._var("step", "i8", ("time",), "time-step count at the sample", "1")
        self._var("dt", "f8", ("time",), "time step in use at the sample", "s")
        self._var("kinetic_energy", "f8", ("time",), "kinetic energy of the fluid per metre of span", "J m-1")
        # with the kinetic energy, the mechanical energy whose change is the work done on the fluid
        # (by moving walls) less what the scheme dissipates: in a closed box it may only fall
        self._var("potential_energy", "f8", ("time",), "gravitational potential energy of the fluid per metre of span, relative to z = 0", "J m-1")
        for name, (long_name, units) in self.series.items():
            self._var(name, "f8", ("time",), long_name, units)

        def station(dim, names, coords):
            ds.createDimension(dim, len(names))
            v = ds.createVariable(f"{dim}_name", str, (dim,))
            v.long_name = f"{dim.replace('_', ' ')} name"
            for k, nm in enumerate(names):
                v[k] = nm
            for cname, values in coords.items():
                c = self._var(f"{dim}_{cname}", "f8", (dim,), f"{cname} position of the {dim.replace('_', ' ')}", "m")
                c[:] = values

        station("gauge", pr.gauge_names, {"x": pr.gauge_x})
        self._var("elevation", "f8", ("time", "gauge"), "free-surface elevation above still water level", "m", coordinates="gauge_x")
        interpolation = INTERPOLATION_NAMES[sc.config.probes.interpolation]
        station("pressure_probe", pr.pressure_names, {"x": pr.pressure_x, "z": pr.pressure_z})
        self._var("pressure", "f8", ("time", "pressure_probe"), f"fluid pressure (gauge, {interpolation})", "Pa", coordinates="pressure_probe_x pressure_probe_z")
        station("velocity_probe", pr.velocity_names, {"x": pr.velocity_x, "z": pr.velocity_z})
        self._var("u", "f8", ("time", "velocity_probe"), f"horizontal fluid velocity ({interpolation})", "m s-1", coordinates="velocity_probe_x velocity_probe_z")
        self._var("w", "f8", ("time", "velocity_probe"), f"vertical fluid velocity ({interpolation})", "m s-1", coordinates="velocity_probe_x velocity_probe_z")

        p = sc.particles
        ds.createDimension("particle", p.n)
        kind = self._var("particle_kind", "i1", ("particle",), "particle kind (0 fluid, 1 boundary)", "1")
        kind[:] = p.in_creation_order(p.kind)
        group = self._var("particle_group", "i2", ("particle",), "rigid object of a boundary particle (0 fixed walls, -1 fluid)", "1")
        group[:] = p.in_creation_order(p.group)
        ds.createDimension("snapshot", None)
        self._var("snapshot_time", "f8", ("snapshot",), "simulated time of the particle snapshot", "s")
        for name, long_name, units in (
            ("x", "particle horizontal position", "m"),
            ("z", "particle vertical position", "m"),
            ("u", "particle horizontal velocity", "m s-1"),
            ("w", "particle vertical velocity", "m s-1"),
            ("rho", "particle density", "kg m-3"),
            ("p", "particle pressure", "Pa"),
        ):
            v = self.ds.createVariable(f"particle_{name}", "f4", ("snapshot", "particle"), zlib=True, complevel=1)
            v.long_name = long_name + " (float32 snapshot)"
            v.units = units
        for name, (dtype, long_name, units) in self.fields.items():
            v = self.ds.createVariable(f"particle_{name}", dtype, ("snapshot", "particle"), zlib=True, complevel=1)
            v.long_name = long_name
            v.units = units

    # -- data -----------------------------------------------------------------------------------
    def sample(self, t, step, dt, kinetic_energy, potential_energy, elevation, pressure, u, w, series: dict[str, float]):
        self._buffer.append(dict(time=t, step=step, dt=dt, kinetic_energy=kinetic_energy, potential_energy=potential_energy, elevation=elevation, pressure=pressure, u=u, w=w, **series))
        if len(self._buffer) >= FLUSH_EVERY:
            self.flush()

    def snapshot(self, t, particles, fields=None):
        k = self._snapshots
        for name, (dtype, _, _) in self.fields.items():
            self.ds[f"particle_{name}"][k, :] = particles.in_creation_order(fields[name]).astype(dtype)
        self.ds["snapshot_time"][k] = t
        for name in ("x", "z", "u", "w", "rho", "p"):
            self.ds[f"particle_{name}"][k, :] = particles.in_creation_order(getattr(particles, name)).astype(np.float32)
        self._snapshots += 1

    def flush(self):
        """Write the buffered samples and sync the file, also with nothing buffered: a snapshot
        written since the last sync must reach the disk before a checkpoint copies the file."""
        if self._buffer:
            a, b = self._written, self._written + len(self._buffer)
            for name in self._buffer[0]:
                values = np.array([row[name] for row in self._buffer])
                self.ds[name][a:b, ...] = values
            self._written = b
            self._buffer.clear()
        self.ds.sync()

    @classmethod
    def reopen(cls, path, scene, series, data_copy, n_samples: int, n_snapshots: int, fields: dict | None = None, command: str = ""):
        """Continue the output of a checkpointed run from its saved copy; ``command`` (the
        resuming command line) is recorded next to the time of the resume."""
        self = cls.__new__(cls)
        self.path = Path(path)
        self.tmp = self.path.with_name(f".{self.path.name}.tmp-{os.getpid()}")
        self.scene, self.series, self.fields = scene, dict(series), dict(fields or {})
        self._buffer, self._written, self._snapshots, self._closed = [], int(n_samples), int(n_snapshots), False
        shutil.copyfile(data_copy, self.tmp)
        self.ds = netCDF4.Dataset(self.tmp, "a")
        self.ds.resumed_at = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        self.ds.resumed_by = command
        return self

    @property
    def n_snapshots(self) -> int:
        return self._snapshots

    @property
    def n_samples(self) -> int:
        return self._written + len(self._buffer)

    def close(self, status: str, **attrs) -> Path:
        """Write remaining samples and final attributes, then move the file into place."""
        if self._closed:
            return self.path
        self.flush()
        self.ds.status = status
        for k, v in attrs.items():
            setattr(self.ds, k, v if not isinstance(v, (dict, list)) else json.dumps(v))
        self.ds.close()
        os.replace(self.tmp, self.path)
        self._closed = True
        return self.path
