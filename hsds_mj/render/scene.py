"""The render scene: a visual-only MuJoCo model of the Huygens train, Titan's haze and the landing site.

Every flight body of ``models/huygens.xml`` becomes a mocap body here, in the same body frame (origin at
the body's CoM, +x the symmetry axis, aft), so 6-DoF poses apply unchanged; the known parts get a
detailed shape (60 deg sphere-cone shield, descent module with 36 spin vanes and HASI booms, back cover,
disk-gap-band canopies with their gap), any other body keeps the primitive geoms of the flight model.
The descent module's foredome, side wall, top platform, vanes and booms, the canopies' diameters, the line
attachment sites and the line lengths are read from the compiled flight model (:func:`flight_rig`). The
``site`` body carries the surface plane and pebbles at the landing point. Nothing here collides or has
dynamics; the GL context is not needed to build it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..physics.quaternion import axis_angle_quat, quat_mul

MODEL_PATH = Path(__file__).resolve().parents[1] / "models" / "huygens.xml"   # shipped in the package
#: Canopy gore colours (even, odd) and metal/foil colours of the rigid parts.
GORE_RGBA = {"pilot": ((0.95, 0.45, 0.10, 1), (0.95, 0.92, 0.85, 1)),
             "main": ((0.95, 0.93, 0.88, 1), (0.93, 0.40, 0.08, 1)),
             "stab": ((0.93, 0.40, 0.08, 1), (0.95, 0.93, 0.88, 1))}
DM_RGBA = (0.78, 0.72, 0.55, 1)
SHIELD_RGBA = (0.33, 0.28, 0.24, 1)
COVER_RGBA = (0.86, 0.86, 0.90, 1)
VANE_RGBA, BOOM_RGBA = (0.82, 0.82, 0.86, 1), (0.25, 0.25, 0.25, 1)
GORES = 16
SKYBOX_SIZE = 32
#: Surface colours (dark plain with bright pebbles, DISR), sun direction (from the sun, world axes).
SOIL_RGB, SOIL_MARK_RGB = (0.36, 0.25, 0.15), (0.50, 0.38, 0.26)
PEBBLE_RGBA = (0.72, 0.64, 0.55, 1)
SUN_DIR = (-0.45, 0.35, -0.82)


@dataclass(frozen=True)
class CanopyShape:
    """Inflated disk-gap-band canopy in its body frame: apex at +x, skirt at -x, lines converging at
    ``confluence_x`` on the axis. Proportions: the Viking-type DGB (disk 0.73 D0, gap 0.042 D0, band
    0.121 D0 of the nominal diameter), inflated to a projected radius of 0.33 D0."""

    diameter_m: float

    @property
    def radius(self) -> float:
        return 0.33 * self.diameter_m

    @property
    def disk_depth(self) -> float:
        return 0.38 * self.radius

    @property
    def gap(self) -> float:
        return 0.042 * self.diameter_m

    @property
    def band(self) -> float:
        return 0.121 * self.diameter_m

    @property
    def length(self) -> float:
        return self.disk_depth + self.gap + self.band

    @property
    def skirt_radius(self) -> float:
        return 0.93 * self.radius

    @property
    def confluence_x(self) -> float:
        """Where the suspension lines meet, 1.1 D0 below the skirt."""
        return -0.5 * self.length - 1.1 * self.diameter_m

    def skirt_points(self, n: int) -> np.ndarray:
        a = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
        r = self.skirt_radius
        return np.column_stack([np.full(n, -0.5 * self.length), r * np.cos(a), r * np.sin(a)])


def revolve(profile, segments: int = 48, phi=(0.0, 2.0 * math.pi), two_sided: bool = False):
    """Surface of revolution about x of a polyline ``profile`` [(x, r), ...]: (vertices, faces), faces
    wound so their normals point to the left of the profile's direction (outward for a profile that
    runs from the nose aft along the outside). A point with r = 0 becomes one pole vertex; a partial
    angle range gives an open patch; ``two_sided`` adds an inner copy, 2 mm in, wound the other way."""
    full = abs(phi[1] - phi[0] - 2.0 * math.pi) < 1e-9
    na = segments if full else segments + 1
    ang = np.linspace(phi[0], phi[1], na, endpoint=not full)
    verts, rings = [], []
    for x, r in profile:
        if r <= 0.0:
            rings.append([len(verts)])
            verts.append((x, 0.0, 0.0))
        else:
            idx = list(range(len(verts), len(verts) + na))
            verts.extend((x, r * math.cos(a), r * math.sin(a)) for a in ang)
            rings.append(idx)
    verts = np.asarray(verts, float)
    faces = []
    nseg = na if full else na - 1
    for (pa, pb), ra, rb in zip(zip(profile[:-1], profile[1:]), rings[:-1], rings[1:]):
        seg = []
        for j in range(nseg):
            j1 = (j + 1) % na
            if len(ra) == 1:
                seg.append((ra[0], rb[j1], rb[j]))
            elif len(rb) == 1:
                seg.append((ra[j], ra[j1], rb[0]))
            else:
                seg.extend([(ra[j], ra[j1], rb[j1]), (ra[j], rb[j1], rb[j])])
        a, b, c = verts[list(seg[0])]
        normal = np.cross(b - a, c - a)
        mid = (a + b + c) / 3.0
        radial = np.array([0.0, mid[1], mid[2]]) / max(math.hypot(mid[1], mid[2]), 1e-12)
        dx, dr = pb[0] - pa[0], pb[1] - pa[1]
        want = np.array([-dr, 0.0, 0.0]) + dx * radial
        if normal @ want < 0:
            seg = [(i, k, j) for i, j, k in seg]
        faces.extend(seg)
    faces = np.asarray(faces, int)
    if two_sided:
        inner, _ = revolve([(x, max(r - 0.002, 0.0) if r > 0 else 0.0) for x, r in profile], segments, phi)
        faces = np.vstack([faces, faces[:, ::-1] + len(verts)])
        verts = np.vstack([verts, inner])
    return verts, faces


def _add_mesh(spec, name, verts, faces, shell=True):
    mesh = spec.add_mesh()
    mesh.name = name
    mesh.uservert = verts.ravel().tolist()
    mesh.userface = faces.ravel().tolist()
    if shell:
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_SHELL
    return name


def _geom(body, gtype, rgba, **kw):
    g = body.add_geom()
    g.type = gtype
    g.rgba = list(rgba)
    g.contype = g.conaffinity = 0
    g.density = 0.0
    for key, value in kw.items():
        setattr(g, key, value)
    return g


def _mesh_geom(body, meshname, rgba, **kw):
    return _geom(body, mujoco.mjtGeom.mjGEOM_MESH, rgba, meshname=meshname, **kw)


def _euler_quat(axis_angles):
    """Quaternion of successive rotations about body axes: [(axis index, degrees), ...]."""
    q = np.array([1.0, 0.0, 0.0, 0.0])
    for axis, deg in axis_angles:
        q = quat_mul(q, axis_angle_quat(np.eye(3)[axis], math.radians(deg)))
    return q.tolist()


@dataclass(frozen=True)
class FlightRig:
    """What the renderer takes from the compiled flight model (DM axes unless marked, m)."""

    riser_attach: np.ndarray        # site dm_riser
    cover_bridle: np.ndarray        # site cover_bridle, back-cover axes
    apex_x_m: float                 # site foredome_apex on the DM axis
    line_m: dict                    # canopy body -> its line's length (tendon range), from the riser site
    canopy_diameter_m: dict         # canopy body -> nominal diameter (its canopy geom's radial size x 2)


def _compiled(model_path):
    spec = mujoco.MjSpec.from_file(str(model_path))
    return spec, spec.compile()


def flight_rig(model_path=MODEL_PATH) -> FlightRig:
    """Sites, line lengths and canopy diameters of the compiled flight model: each tendon's last site is on
    the canopy it holds."""
    _, m = _compiled(model_path)
    line_m, diameter = {}, {}
    for t in range(m.ntendon):
        last = m.wrap_objid[m.tendon_adr[t] + m.tendon_num[t] - 1]
        name = m.body(m.site_bodyid[last]).name
        line_m[name] = float(m.tendon_range[t, 1])
        diameter[name] = 2.0 * float(m.geom(f"{name}_canopy").size[1])
    return FlightRig(riser_attach=m.site("dm_riser").pos.copy(), cover_bridle=m.site("cover_bridle").pos.copy(),
                     apex_x_m=float(m.site("foredome_apex").pos[0]), line_m=line_m, canopy_diameter_m=diameter)


#: The packaged flight model's rig (the replay's line lengths and attachment points, the canopies' sizes).
RIG = flight_rig()
CANOPY_DIAMETER_M = RIG.canopy_diameter_m


def _build_dm(spec, body, flight):
    """The foredome cap (its radius from the flight model's visual cap: R = (r^2 + h^2) / 2h), the side
    wall and the top platform revolved, and the flight model's vanes and booms."""
    fspec, m = flight
    apex = float(m.site("foredome_apex").pos[0])
    h, r = (float(c) for c in m.geom("dm_foredome_visual").size[0:2])
    dome_r = (r * r + h * h) / (2.0 * h)
    wall, top = m.geom("dm_body"), m.geom("dm_top_platform")
    u = np.linspace(0.0, math.asin(r / dome_r), 10)
    prof = [(apex + dome_r * (1.0 - math.cos(a)), dome_r * math.sin(a)) for a in u]
    prof += [(float(wall.pos[0] + wall.size[1]), r), (float(top.pos[0]), float(top.size[0])), (float(top.pos[0]), 0.0)]
    v, f = revolve(prof)
    _mesh_geom(body, _add_mesh(spec, "dm_shape", v, f, shell=False), DM_RGBA)
    _geom(body, mujoco.mjtGeom.mjGEOM_CYLINDER, (0.45, 0.45, 0.47, 1), size=[0.3, 0.03, 0], pos=[0.36, 0, 0],
          quat=_euler_quat([(1, 90)]))
    for g in fspec.body("dm").geoms:                  # spin vanes and HASI booms, as the flight model has them
        if g.classname.name == "vane":
            _copy_geom(body, m, g.id, VANE_RGBA)
        elif g.name.startswith("hasi_boom"):
            _copy_geom(body, m, g.id, BOOM_RGBA)


def _build_shield(spec, body, flight):
    # 60 deg half-angle sphere-cone, 2.7 m, nose radius 1.25 m; nose 0.42 m ahead of the shield's CoM.
    xn, rn, half = -0.42, 1.25, math.radians(60.0)
    u = np.linspace(0.0, math.pi / 2 - half, 6)
    prof = [(xn + rn * (1 - math.cos(a)), rn * math.sin(a)) for a in u]
    x_t, r_t = prof[-1]
    prof += [(x_t + (1.30 - r_t) / math.tan(half), 1.30), (x_t + (1.35 - r_t) / math.tan(half) + 0.02, 1.35),
             (x_t + (1.35 - r_t) / math.tan(half) + 0.06, 1.33), (-0.18, 0.62), (xn + 0.06, 0.0)]
    v, f = revolve(prof)
    _mesh_geom(body, _add_mesh(spec, "shield_shape", v, f, shell=False), SHIELD_RGBA)
    # shock layer ahead of the nose: transparent and glowing during the entry (alpha set per frame)
    _geom(body, mujoco.mjtGeom.mjGEOM_ELLIPSOID, (1.0, 0.55, 0.2, 0.0), size=[0.32, 1.55, 1.55],
          pos=[xn - 0.12, 0, 0], material="glow", name="shock_layer")


def _build_cover(spec, body, flight):
    v, f = revolve([(-0.45, 1.345), (0.10, 0.85), (0.40, 0.42), (0.45, 0.30), (0.45, 0.0)], two_sided=True)
    _mesh_geom(body, _add_mesh(spec, "cover_shape", v, f), COVER_RGBA)


def _build_canopy(spec, body, name, diameter):
    c = CanopyShape(diameter)
    x_edge = 0.5 * c.length - c.disk_depth
    u = np.linspace(0.12, math.pi / 2, 8)             # vent at the apex
    disk = [(x_edge + c.disk_depth * math.cos(a), c.radius * math.sin(a)) for a in u]
    band_top = x_edge - c.gap
    band = [(band_top, 0.98 * c.radius), (-0.5 * c.length, c.skirt_radius)]
    step = 2.0 * math.pi / GORES
    for parity in (0, 1):
        for part, prof in (("disk", disk), ("band", band)):
            vs, fs, n = [], [], 0
            for k in range(parity, GORES, 2):
                v, f = revolve(prof, segments=4, phi=(k * step, (k + 1) * step), two_sided=True)
                vs.append(v)
                fs.append(f + n)
                n += len(v)
            mesh = _add_mesh(spec, f"{name}_{part}_{parity}", np.vstack(vs), np.vstack(fs))
            _mesh_geom(body, mesh, GORE_RGBA[name][parity])


def _copy_geom(body, m, gid, rgba):
    """Geom ``gid`` of the compiled flight model ``m``, in its body frame, coloured ``rgba``."""
    _geom(body, mujoco.mjtGeom(int(m.geom_type[gid])), rgba, size=list(m.geom_size[gid]), pos=list(m.geom_pos[gid]),
          quat=list(m.geom_quat[gid]))


def _copy_geoms(body, m, name):
    """Primitive visual geoms of a flight-model body the renderer has no dedicated shape for."""
    bid = m.body(name).id
    for gid in range(m.ngeom):
        if m.geom_bodyid[gid] == bid and m.geom_type[gid] != mujoco.mjtGeom.mjGEOM_MESH and m.geom_group[gid] <= 2:
            _copy_geom(body, m, gid, m.geom_rgba[gid])


BUILDERS = {"dm": _build_dm, "shield": _build_shield, "cover": _build_cover}


def flight_bodies(model_path=MODEL_PATH) -> dict:
    """Free bodies of the flight model with their stowed pose relative to the DM: name -> (pos, quat)."""
    _, m = _compiled(model_path)
    out = {}
    for j in range(m.njnt):
        if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
            b = m.jnt_bodyid[j]
            out[m.body(b).name] = (m.body_pos[b].copy(), m.body_quat[b].copy())
    dm = out.get("dm", (np.zeros(3), None))[0]
    return {k: (p - dm, q) for k, (p, q) in out.items()}


def _ground_texture(spec):
    tex = spec.add_texture()
    tex.name = "soil"
    tex.type = mujoco.mjtTexture.mjTEXTURE_2D
    tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_FLAT
    tex.mark = mujoco.mjtMark.mjMARK_RANDOM
    tex.random = 0.08
    tex.width = tex.height = 256
    tex.rgb1 = list(SOIL_RGB)
    tex.rgb2 = list(SOIL_RGB)
    tex.markrgb = list(SOIL_MARK_RGB)
    mat = spec.add_material()
    mat.name = "soil"
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "soil"
    mat.texuniform = True
    mat.texrepeat = [0.5, 0.5]
    mat.specular = 0.05
    mat.shininess = 0.05


def _glow_material(spec):
    mat = spec.add_material()
    mat.name = "glow"
    mat.emission = 1.0
    mat.specular = 0.0


def _skybox(spec):
    tex = spec.add_texture()
    tex.name = "sky"
    tex.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    tex.width = tex.height = SKYBOX_SIZE
    tex.rgb1 = [0.8, 0.55, 0.25]
    tex.rgb2 = [0.3, 0.18, 0.08]


def _site(spec, seed=2005):
    body = spec.worldbody.add_body()
    body.name = "site"
    body.mocap = True
    _geom(body, mujoco.mjtGeom.mjGEOM_PLANE, (1, 1, 1, 1), size=[2.0e5, 2.0e5, 5.0e3], material="soil")
    rng = np.random.default_rng(seed)
    for _ in range(90):                               # 5-15 cm stones within 25 m (DISR, FACTS §4)
        r = 25.0 * math.sqrt(rng.uniform(0.02, 1.0))
        a = rng.uniform(0.0, 2.0 * math.pi)
        s = rng.uniform(0.025, 0.075)
        _geom(body, mujoco.mjtGeom.mjGEOM_ELLIPSOID, PEBBLE_RGBA, size=[s, 0.8 * s, 0.45 * s],
              pos=[r * math.cos(a), r * math.sin(a), 0.0], quat=_euler_quat([(2, rng.uniform(0, 360))]))


def build_scene(width: int, height: int, model_path=MODEL_PATH) -> mujoco.MjModel:
    """Compile the render scene for an offscreen buffer of ``width`` x ``height`` pixels."""
    flight = _compiled(model_path)
    rig = flight_rig(model_path)
    spec = mujoco.MjSpec()
    spec.compiler.degree = True
    vis = spec.visual
    vis.global_.offwidth, vis.global_.offheight = int(width), int(height)
    vis.global_.fovy = 45.0
    vis.quality.shadowsize = 0
    vis.headlight.ambient = [0.30, 0.25, 0.20]
    vis.headlight.diffuse = [0.35, 0.32, 0.28]
    vis.headlight.specular = [0.05, 0.05, 0.05]
    vis.map.znear = 0.01
    vis.map.zfar = 1.0e4                           # x extent 10 m: 100 km (a larger far plane breaks the skybox)
    _ground_texture(spec)
    _skybox(spec)
    _glow_material(spec)
    sun = spec.worldbody.add_light()
    sun.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    sun.dir = list(SUN_DIR)
    sun.castshadow = False
    sun.diffuse = [0.75, 0.62, 0.45]
    sun.specular = [0.15, 0.12, 0.1]
    for name in flight_bodies(model_path):
        body = spec.worldbody.add_body()
        body.name = name
        body.mocap = True
        if name in BUILDERS:
            BUILDERS[name](spec, body, flight)
        elif name in rig.canopy_diameter_m:
            _build_canopy(spec, body, name, rig.canopy_diameter_m[name])
        else:
            _copy_geoms(body, flight[1], name)
    _site(spec)
    model = spec.compile()
    model.stat.extent = 10.0
    model.stat.center[:] = 0.0
    return model


def sky_texture(top, horizon, bottom, size: int = SKYBOX_SIZE) -> np.ndarray:
    """Skybox texel data (6 faces, +x -x +y -y +z -z, MuJoCo's z up) graded from ``top`` through
    ``horizon`` to ``bottom`` colours (RGB in 0..1) by the elevation of each texel's direction."""
    u = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    a, b = np.meshgrid(u, u, indexing="ij")          # rows, columns of a face
    one = np.ones_like(a)
    # MuJoCo's skybox faces are stored in the order of the GL cube map; z of each texel direction
    faces_z = [-a, -a, one, -one, -a, -a]
    faces_len = [np.sqrt(1 + a ** 2 + b ** 2)] * 6
    top, horizon, bottom = (np.asarray(c, float) for c in (top, horizon, bottom))
    out = []
    for z, n in zip(faces_z, faces_len):
        s = np.clip(z / n, -1.0, 1.0)[..., None]
        up = np.clip(s, 0.0, 1.0) ** 0.6
        down = np.clip(-s, 0.0, 1.0) ** 0.5
        rgb = horizon + (top - horizon) * up + (bottom - horizon) * down
        out.append(rgb)
    return (np.clip(np.stack(out), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
