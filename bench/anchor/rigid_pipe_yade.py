# YADE 2023.02a twin of cases/rigid_pipe: the settled packing of an fdcosim
# rigid_pipe run, the same six walls (frictionless, the top one a servo at the
# case's surcharge, as fdcosim keeps it during the pull), the same 24 x 12
# triangulated pipe moved along x at the case's speed, the paper's contact law
# with fdcosim's numbers, local damping 0.2, fdcosim's timestep. Writes a CSV
# of the pull at fdcosim's record interval (the columns of its pull.csv).
#
# usage (from the repository root):
#   yade -n -x -j 1 bench/anchor/rigid_pipe_yade.py RUN_DIR OUT.csv [options]
# RUN_DIR is the --out directory of `fdcosim run cases/rigid_pipe`; read from it:
#   snapshots/particles_000000.h5  the snapshot written right before the pull:
#                                  sphere ids, positions, radii, velocities,
#                                  angular velocities
#   state.h5                       saved at the same step: timestep, wall
#                                  positions, servo speed, pipe vertices, and
#                                  the contact histories (shear forces, rolling
#                                  moments) of the sphere pairs and of the pipe
# and the case for the materials, pipe, pull and servo settings: --case, by
# default RUN_DIR/case.toml (fdcosim run writes the case there with its --set
# overrides), else cases/rigid_pipe/case.toml.
#
# How fdcosim's conventions are reproduced in YADE (checked on two-body
# contacts in YADE 2023.02a, see README.md "YADE twin of cases/rigid_pipe"):
#   - sphere-sphere K_N = 2 E r1 r2 / (r1 + r2) (paper eq. 3-4): YADE's
#     Ip2_CohFrictMat_CohFrictMat_CohFrictPhys gives exactly this for equal
#     young; K_T = poisson x K_N with poisson = 0.7 (alpha of Table 2);
#   - walls and pipe "rigid", K_N = 2 E r: YADE's box walls (refR1 = r) and
#     facets (refR1 = 2 r) give 2 E r only for a rigid wall material, so walls
#     and pipe get young = 1e9 x E (K_N within 1e-9 of 2 E r), poisson 0.7;
#   - rolling (eq. 6-8): YADE's kr = alphaKr r1 r2 K_T and maxRollPl =
#     eta min(r1, r2) are replaced on every sphere pair by fdcosim's defaults,
#     paper eq. 8 K_r = beta ((r1+r2)/2)^2 K_T and eq. 7 M_lim = eta F_N
#     (r1+r2)/2 (--rolling yade keeps YADE's); no twisting spring (alphaKtw 0,
#     fdcosim's pair has twisting off); walls and pipe without moments;
#   - friction: soil 45 deg, walls 0, pipe 40 deg (YADE takes the smaller of
#     the two materials' angles);
#   - NewtonIntegrator damping 0.2 (dampGravity, as fdcosim), gravity -9.81 z;
#   - the servo top wall: fdcosim's law (servo_control.hpp), v = gain (s A - F)
#     / (k_wall dt), |v| <= v_max, k_wall = contacts on the wall x the mean 2 E r
#     of the spheres, applied after the step as fdcosim's ServoWall::advance.
# What is not the same, by construction: YADE's facet contact is one contact
# per (sphere, triangle), fdcosim's one per (sphere, surface) at the closest
# point of the whole surface, with its history carried from triangle to
# triangle (triangle_surface.hpp). A sphere over one of the 24 convex edges
# along the pipe touches both facets there at the same point, so YADE counts
# it twice (37 of the 262 spheres on the pipe at the start: the normal force
# on the pipe 637 N against fdcosim's 533 N for the same overlaps), and a
# sphere sliding onto the next triangle starts a new contact with no shear
# force. --pipe surface replaces the facets by fdcosim's rule, evaluated here
# in Python (closest point of the whole triangulated surface, one contact per
# sphere, its history kept; the same K_N = 2 E r, K_T, Coulomb limit and
# kinematics as triangle_surface.cpp) and applied to the spheres through
# O.forces: a variant that isolates the facet contact.
import argparse, math, sys, time
import numpy as np
import h5py
try:
    import tomllib
except ImportError:  # Python < 3.11
    import tomli as tomllib
import yade, yade.config
from yade import utils

ap = argparse.ArgumentParser(description="YADE twin of fdcosim's cases/rigid_pipe")
ap.add_argument("run_dir", help="output directory of an fdcosim rigid_pipe run")
ap.add_argument("out_csv", help="CSV to write (time, displacement, pull_force, ...)")
ap.add_argument("--case", default="", help="the case file of that run (default RUN_DIR/case.toml, else "
                "cases/rigid_pipe/case.toml)")
ap.add_argument("--rolling", choices=["paper", "yade"], default="paper",
                help="rolling stiffness/limit: fdcosim's (paper eq. 7-8, default) or YADE's own")
ap.add_argument("--rolling-every", type=int, default=1,
                help="steps between two passes that set the paper's rolling numbers on new contacts")
ap.add_argument("--no-history", action="store_true",
                help="start with zero shear forces and rolling moments (no import of fdcosim's contact histories)")
ap.add_argument("--no-velocities", action="store_true", help="start the spheres at rest")
ap.add_argument("--pipe", choices=["facets", "surface"], default="facets",
                help="pipe contact: YADE facets (default) or fdcosim's one contact per sphere and surface")
ap.add_argument("--top", choices=["servo", "fixed"], default="servo", help="top wall during the pull")
ap.add_argument("--dt", type=float, default=0.0, help="timestep, s (0: fdcosim's, from state.h5)")
ap.add_argument("--speed", type=float, default=0.0, help="pull speed, m/s (0: the case's)")
ap.add_argument("--displacement", type=float, default=0.0, help="pull distance, m (0: the case's)")
args = ap.parse_args(sys.argv[1:])
if not args.case:
    import os
    args.case = os.path.join(args.run_dir, "case.toml")
    if not os.path.exists(args.case):
        args.case = "cases/rigid_pipe/case.toml"

with open(args.case, "rb") as fh:
    case = tomllib.load(fh)["dem"]
soil_c, walls_c, iface_c = case.get("soil", {}), case.get("walls", {}), case.get("interface", {})
box_c, pipe_c, pull_c, out_c = case["box"], case["pipe"], case.get("pull", {}), case.get("output", {})
E = soil_c.get("particle_modulus", 150e6)
RHO = soil_c.get("density", 2720.0)
ALPHA = soil_c.get("stiffness_ratio", 0.7)
PHI = soil_c.get("friction_angle", 45.0)
BETA_R = soil_c.get("rolling_coefficient", 0.15)
ETA_R = soil_c.get("rolling_limit", 1.0)
WALL_PHI = walls_c.get("friction_angle", 0.0)
IFACE_ALPHA = iface_c.get("stiffness_ratio", 0.7)
IFACE_PHI = iface_c.get("friction_angle", 40.0)
for name, sec in (("walls", walls_c), ("interface", iface_c)):
    if sec.get("stiffness", "rigid") != "rigid":
        raise SystemExit("this twin implements stiffness = \"rigid\" only (dem.%s)" % name)
if abs(IFACE_ALPHA - ALPHA) > 1e-12:
    raise SystemExit("interface and soil stiffness ratios differ: YADE's poisson is one per material")
SURCHARGE = box_c.get("surcharge", 5.6e3)
SERVO_GAIN = box_c.get("servo_gain", 0.3)
SERVO_VMAX = box_c.get("servo_max_speed", 0.5)
N_AROUND, N_ALONG = pipe_c.get("n_around", 24), pipe_c.get("n_along", 40)
SPEED = args.speed or pull_c.get("speed", 0.02)
DISPLACEMENT = args.displacement or pull_c.get("displacement", 0.005)
RECORD_INTERVAL = out_c.get("record_interval", 1e-3)
DAMPING = case.get("local_damping", 0.2)
RIGID = 1e9  # wall/pipe young = RIGID x E: K_N = 2 E r (1 - O(1e-9))

# --- the packing and the state right before the pull -------------------------
snap = h5py.File(args.run_dir + "/snapshots/particles_000000.h5", "r")
state = h5py.File(args.run_dir + "/state.h5", "r")
pid = snap["particles/id"][()]
order = np.argsort(pid)
if not np.array_equal(pid[order], np.arange(len(pid))):
    raise SystemExit("snapshot ids are not 0..n-1")
pos = snap["particles/position"][()][order]
rad = snap["particles/radius"][()][order]
vel = snap["particles/velocity"][()][order]
angvel = snap["particles/angular_velocity"][()][order]
if snap["particles"].attrs["step"] != state["state"].attrs["step"]:
    raise SystemExit("snapshot and state.h5 are not of the same step")
walls = {}
for k in range(len(state["state/boundaries"])):
    g = state["state/boundaries/%d" % k]
    walls[g.attrs["name"].decode()] = g
lower = walls["bottom"]["point"][()]
upper = walls["x_max"]["point"][()]
x0, x1, y0, y1, z0 = lower[0], upper[0], lower[1], walls["y_max"]["point"][()][1], lower[2]
z_top = walls["top"]["point"][()][2]
top_v0 = walls["top"]["velocity"][()]
verts = walls["pipe"]["vertex_positions"][()]
if len(verts) != N_AROUND * (N_ALONG + 1):
    raise SystemExit("pipe has %d vertices, the case %d x %d" % (len(verts), N_AROUND, N_ALONG))
DT = args.dt or float(state["state"].attrs["dt"])

# --- materials: fdcosim's numbers --------------------------------------------
soil = O.materials.append(CohFrictMat(young=E, poisson=ALPHA, frictionAngle=math.radians(PHI), density=RHO,
        alphaKr=BETA_R, alphaKtw=0.0, etaRoll=ETA_R, etaTwist=-1.0, momentRotationLaw=BETA_R > 0,
        isCohesive=False, label="soil"))
wallmat = O.materials.append(CohFrictMat(young=RIGID * E, poisson=ALPHA, frictionAngle=math.radians(WALL_PHI),
        density=RHO, alphaKr=0.0, alphaKtw=0.0, etaRoll=-1.0, momentRotationLaw=False, isCohesive=False,
        label="wall"))
ifacemat = O.materials.append(CohFrictMat(young=RIGID * E, poisson=IFACE_ALPHA,
        frictionAngle=math.radians(IFACE_PHI), density=RHO, alphaKr=0.0, alphaKtw=0.0, etaRoll=-1.0,
        momentRotationLaw=False, isCohesive=False, label="interface"))

# masks: spheres meet walls and pipe; walls and pipe facets never meet each other
M_SPHERE, M_WALL, M_PIPE = 1 | 2, 1, 2
# --- spheres: body id = fdcosim particle id -----------------------------------
sphere_ids = []
for i in range(len(rad)):
    b = utils.sphere(tuple(pos[i]), float(rad[i]), material=soil, mask=M_SPHERE)
    sphere_ids.append(O.bodies.append(b))
assert sphere_ids[0] == 0 and sphere_ids[-1] == len(rad) - 1

# --- six walls: boxes whose inner faces are fdcosim's planes, oversized so that
# every sphere meets a face, never a box edge --------------------------------
H, M = 0.05, 0.1  # half thickness, overhang, m
cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
zc, zh = 0.5 * (z0 + z_top), 0.5 * (z_top - z0) + M
def wall_box(centre, half):
    return O.bodies.append(utils.box(centre, half, fixed=True, material=wallmat, mask=M_WALL, wire=True))
wall_bottom = wall_box((cx, cy, z0 - H), (0.5 * (x1 - x0) + M, 0.5 * (y1 - y0) + M, H))
wall_xmin = wall_box((x0 - H, cy, zc), (H, 0.5 * (y1 - y0) + M, zh))
wall_xmax = wall_box((x1 + H, cy, zc), (H, 0.5 * (y1 - y0) + M, zh))
wall_ymin = wall_box((cx, y0 - H, zc), (0.5 * (x1 - x0) + M, H, zh))
wall_ymax = wall_box((cx, y1 + H, zc), (0.5 * (x1 - x0) + M, H, zh))
wall_top = wall_box((cx, cy, z_top + H), (0.5 * (x1 - x0) + M, 0.5 * (y1 - y0) + M, H))
TOP_AREA = (x1 - x0) * (y1 - y0)

# --- the pipe: fdcosim's make_cylinder_surface triangles on its vertices ------
def vid(ring, k):
    return ring * N_AROUND + k % N_AROUND
triangles = []
for j in range(N_ALONG):
    for k in range(N_AROUND):
        triangles.append((vid(j, k), vid(j, k + 1), vid(j + 1, k + 1)))
        triangles.append((vid(j, k), vid(j + 1, k + 1), vid(j + 1, k)))
facet_ids = []
for t in triangles:
    if args.pipe != "facets":
        break
    f = utils.facet([tuple(verts[v]) for v in t], material=ifacemat, fixed=True, mask=M_PIPE, wire=True)
    facet_ids.append(O.bodies.append(f))
triangle_of = {fid: t for t, fid in enumerate(facet_ids)}
facet_set = set(facet_ids)

rmin = float(rad.min())


class SurfacePipe:
    """fdcosim's TriangleSurface contact for the rigid pipe (--pipe surface): one
    contact per sphere at the closest point of the whole triangulated surface,
    K_N = 2 E r, K_T = alpha K_N, tan(delta) limit, the shear force incremental
    and rotated with the contact frame, its history kept per sphere while the
    contact lasts (triangle_surface.cpp interact, contact_law.hpp)."""

    def __init__(self):
        self.V0 = verts.copy()  # vertex positions at the start of the pull
        self.T = np.array(triangles)
        self.dx = (verts[N_AROUND, 0] - verts[0, 0])  # ring spacing along x
        self.xs = verts[0, 0]
        self.cy, self.cz = verts[:N_AROUND, 1].mean(), verts[:N_AROUND, 2].mean()
        self.R = np.hypot(verts[0, 1] - self.cy, verts[0, 2] - self.cz)
        self.tan = math.tan(math.radians(IFACE_PHI))
        self.offset = 0.0  # pipe displacement along x so far
        self.hist = {}  # sphere id -> (shear force, normal)
        self.cand = np.zeros(0, int)
        self.contacts = []  # (id, F_N, force on sphere) of the last step
        self.refresh_every, self.n = 50, 0  # candidates: within 2 mm, refreshed every 50 steps

    def refresh(self):
        X = pos_now()
        d = np.hypot(X[:, 1] - self.cy, X[:, 2] - self.cz) - rad
        self.cand = np.where(d < self.R + 2e-3)[0]

    def closest(self, P):
        """Closest points of the surface (shifted by self.offset) to the points P."""
        n = len(P)
        j = np.clip(np.floor((P[:, 0] - self.offset - self.xs) / self.dx).astype(int), 0, N_ALONG - 1)
        phi = np.arctan2(-(P[:, 1] - self.cy), P[:, 2] - self.cz) % (2 * math.pi)
        k = np.floor(phi / (2 * math.pi / N_AROUND)).astype(int) % N_AROUND
        tri = []
        for dj in (-1, 0, 1):
            for dk in (-1, 0, 1):
                jj = np.clip(j + dj, 0, N_ALONG - 1)
                kk = (k + dk) % N_AROUND
                q = jj * N_AROUND + kk
                tri += [2 * q, 2 * q + 1]
        tri = np.stack(tri, axis=1)  # n x 18
        shift = np.array([self.offset, 0.0, 0.0])
        A = self.V0[self.T[tri, 0]] + shift
        B = self.V0[self.T[tri, 1]] + shift
        C = self.V0[self.T[tri, 2]] + shift
        Q = closest_on_triangles(np.repeat(P[:, None, :], tri.shape[1], axis=1), A, B, C)
        d2 = ((P[:, None, :] - Q) ** 2).sum(axis=2)
        best = np.argmin(d2, axis=1)
        return Q[np.arange(n), best]

    def apply(self):
        if self.n % self.refresh_every == 0:
            self.refresh()
        self.n += 1
        ids = self.cand
        self.contacts = []
        states = [O.bodies[int(i)].state for i in ids]
        hist, self.hist = self.hist, {}
        if len(ids):
            P = np.array([st.pos for st in states])
            off = P - self.closest(P)
            dist = np.linalg.norm(off, axis=1)
            t = np.where(rad[ids] - dist > 0)[0]
        else:
            t = np.zeros(0, int)
        if len(t):
            I = ids[t]
            r = rad[I]
            n = off[t] / dist[t, None]
            overlap = r - dist[t]
            v = np.array([states[m].vel for m in t])
            w = np.array([states[m].angVel for m in t])
            zero = np.zeros(3)
            ft = np.array([hist[i][0] if i in hist else zero for i in I])
            n_prev = np.array([hist[i][1] if i in hist else n[k] for k, i in enumerate(I)])
            # sphere_boundary_kinematics (body 1 the surface, body 2 the sphere)
            frame = np.cross(n_prev, n)
            twist = (0.5 * DT * (n_prev * w).sum(axis=1))[:, None] * n_prev
            arm = -(r - 0.5 * overlap)[:, None] * n
            rel = v + np.cross(w, arm) - np.array([SPEED, 0.0, 0.0])
            dus = DT * (rel - (n * rel).sum(axis=1)[:, None] * n)
            kn = 2.0 * E * r
            ft = ft - np.cross(ft, frame)
            ft = ft - np.cross(ft, twist)
            ft = ft - (IFACE_ALPHA * kn)[:, None] * dus
            fn = kn * overlap
            fmax = fn * self.tan
            norm_ft = np.linalg.norm(ft, axis=1)
            over = norm_ft > fmax
            ft[over] *= (fmax[over] / norm_ft[over])[:, None]  # Coulomb (eq. 5)
            f_sphere = fn[:, None] * n + ft  # minus the force on the surface
            torque = np.cross(arm, f_sphere)
            for k, i in enumerate(I):
                i = int(i)
                O.forces.addF(i, Vector3(*f_sphere[k]))
                O.forces.addT(i, Vector3(*torque[k]))
                self.hist[i] = (ft[k], n[k])
            self.contacts = list(zip(I.tolist(), fn, f_sphere))
        self.offset += SPEED * DT  # the surface moves after the step's forces (fdcosim's advance)


def closest_on_triangles(P, A, B, C):
    """Closest points of triangles ABC to points P (arrays ... x 3; Ericson's regions)."""
    dot = lambda u, v: (u * v).sum(axis=-1)
    AB, AC, AP = B - A, C - A, P - A
    d1, d2 = dot(AB, AP), dot(AC, AP)
    BP = P - B; d3, d4 = dot(AB, BP), dot(AC, BP)
    CP = P - C; d5, d6 = dot(AB, CP), dot(AC, CP)
    vc = d1 * d4 - d3 * d2
    vb = d5 * d2 - d1 * d6
    va = d3 * d6 - d5 * d4
    with np.errstate(divide="ignore", invalid="ignore"):
        den = 1.0 / (va + vb + vc)
        out = A + (vb * den)[..., None] * AB + (vc * den)[..., None] * AC  # face
        done = np.zeros(P.shape[:-1], bool)
        def put(mask, value):
            nonlocal out, done
            m = mask & ~done
            out = np.where(m[..., None], value, out)
            done |= m
        put((d1 <= 0) & (d2 <= 0), A)
        put((d3 >= 0) & (d4 <= d3), B)
        put((d6 >= 0) & (d5 <= d6), C)
        put((vc <= 0) & (d1 >= 0) & (d3 <= 0), A + (d1 / (d1 - d3))[..., None] * AB)
        put((vb <= 0) & (d2 >= 0) & (d6 <= 0), A + (d2 / (d2 - d6))[..., None] * AC)
        put((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0),
            B + ((d4 - d3) / ((d4 - d3) + (d5 - d6)))[..., None] * (C - B))
    return out


def pos_now():
    return np.array([O.bodies[i].state.pos for i in range(len(rad))])


surface = SurfacePipe() if args.pipe == "surface" else None
mean_k_wall = float(np.mean(2.0 * E * rad))  # fdcosim ServoWall::mean_contact_stiffness (rigid walls)

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb(), Bo1_Facet_Aabb()], verletDist=0.1 * rmin),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(), Ig2_Box_Sphere_ScGeom6D(), Ig2_Facet_Sphere_ScGeom6D()],
                    [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
                    [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True,
                                                              always_use_moment_law=True)]),
    PyRunner(iterPeriod=1, command="surface.apply()", label="surface_runner", dead=True),
    NewtonIntegrator(damping=DAMPING, gravity=(0, 0, -9.81), label="newton"),
    PyRunner(iterPeriod=1, command="after_step()", label="runner", dead=True),
]
O.dt = DT

def set_paper_rolling():
    """fdcosim's rolling numbers on every sphere pair: K_r = beta ((r1+r2)/2)^2 K_T,
    M_lim / F_N = eta (r1+r2)/2 (YADE's Ip2 gives beta r1 r2 K_T and eta min(r1, r2))."""
    for i in O.interactions:
        p = i.phys
        if p is None or not p.momentRotationLaw:
            continue
        g = i.geom
        rm = 0.5 * (g.refR1 + g.refR2)
        p.kr = BETA_R * rm * rm * p.ks
        p.maxRollPl = ETA_R * rm if ETA_R >= 0 else -1.0

# --- step 0: the interactions made at the imported positions, nothing moves ---
for i in range(len(rad)):
    O.bodies[i].state.vel = (0, 0, 0)
    O.bodies[i].state.angVel = (0, 0, 0)
newton.dead = True
O.step()
newton.dead = False
n_ss = n_sf = n_sw = 0
for i in O.interactions:
    if not i.isReal:
        continue
    a, b = i.id1, i.id2
    if a in facet_set or b in facet_set:
        n_sf += 1
    elif a < len(rad) and b < len(rad):
        n_ss += 1
    else:
        n_sw += 1
print("twin: %d spheres, %d facets, dt %.6g s; at the start %d sphere pairs, %d sphere-facet and %d sphere-wall "
      "contacts (fdcosim state: %d pairs, %d on the pipe)" % (len(rad), len(facet_ids), DT, n_ss, n_sf, n_sw,
      len(state["state/pairs/ids"]), len(walls["pipe"]["history/ids"])))
if args.rolling == "paper":
    set_paper_rolling()

# --- fdcosim's contact histories onto YADE's interactions ---------------------
if not args.no_history:
    ids = state["state/pairs/ids"][()]
    shear = state["state/pairs/shear_force"][()]
    moment = state["state/pairs/rolling_moment"][()]
    hist = {(int(a), int(b)): k for k, (a, b) in enumerate(ids)}  # body 1 = ids[0] (normal 1 -> 2)
    ph = walls["pipe"]["history"]
    pipe_hist = {}
    for (p, t), f in zip(ph["ids"][()], ph["shear_force"][()]):
        pipe_hist[int(p)] = (int(t), f)
    set_pairs = missing = 0
    facet_contacts = {}
    for i in O.interactions:
        if not i.isReal:
            continue
        a, b = i.id1, i.id2
        if a in facet_set or b in facet_set:
            s, f = (b, a) if a in facet_set else (a, b)
            facet_contacts.setdefault(s, []).append(i)
            continue
        if a >= len(rad) or b >= len(rad):
            continue  # frictionless walls: no shear history
        k = hist.get((a, b)); sign = 1.0
        if k is None:
            k = hist.get((b, a)); sign = -1.0
        if k is None:
            missing += 1
            continue
        i.phys.shearForce = Vector3(*(sign * shear[k]))
        i.phys.moment_bending = Vector3(*(sign * moment[k]))
        set_pairs += 1
    set_pipe = 0
    if surface is not None:  # fdcosim's own pipe history: shear force and last normal per sphere
        for (p, t), f, nrm in zip(ph["ids"][()], ph["shear_force"][()], ph["normal"][()]):
            surface.hist[int(p)] = (np.array(f), np.array(nrm))
            set_pipe += 1
    for s, contacts in facet_contacts.items():
        if s not in pipe_hist:
            continue
        t, f = pipe_hist[s]
        # the history goes to the contact on fdcosim's triangle, else to the deepest
        target = [c for c in contacts if triangle_of[c.id1] == t]
        c = target[0] if target else max(contacts, key=lambda c: c.geom.penetrationDepth)
        n = np.array(c.geom.normal)
        f = np.array(f) - np.dot(f, n) * n  # into YADE's tangent plane (the same up to the facet's tilt)
        c.phys.shearForce = Vector3(*f)
        set_pipe += 1
    print("twin: histories set on %d sphere pairs (%d YADE pairs without one) and %d pipe contacts" %
          (set_pairs, missing, set_pipe))

# --- velocities and the motions of the pull ------------------------------------
if not args.no_velocities:
    for i in range(len(rad)):
        O.bodies[i].state.vel = Vector3(*vel[i])
        O.bodies[i].state.angVel = Vector3(*angvel[i])
for fid in facet_ids:
    O.bodies[fid].state.vel = (SPEED, 0, 0)
O.bodies[wall_top].state.vel = Vector3(*top_v0) if args.top == "servo" else Vector3(0, 0, 0)

n_steps = int(math.ceil(DISPLACEMENT / SPEED / DT))
record_every = max(1, int(RECORD_INTERVAL / DT))
iter0 = O.iter
out = open(args.out_csv, "w")
out.write("# YADE %s twin of %s (%s), rolling %s, history %s, top %s, dt %.6g\n" % (
    yade.config.version, args.case, args.run_dir, args.rolling, "no" if args.no_history else "fdcosim's", args.top, DT))
out.write("time,displacement,pull_force,normal_force_sum,top_stress,n_contacts,n_spheres_on_pipe\n")
wall_start = time.time()

def after_step():
    n = O.iter - iter0 + 1  # O.iter counts the step once its engines have run
    if args.rolling == "paper" and n % args.rolling_every == 0:
        set_paper_rolling()
    f_top = O.forces.f(wall_top, sync=True)[2]  # the spheres push it up: +z
    if args.top == "servo":
        n_top = sum(1 for i in O.interactions.withBody(wall_top) if i.isReal)
        error = SURCHARGE * TOP_AREA - f_top
        k_wall = n_top * mean_k_wall
        v = (SERVO_VMAX if error > 0 else -SERVO_VMAX) if k_wall <= 0 else SERVO_GAIN * error / (k_wall * DT)
        v = max(-SERVO_VMAX, min(SERVO_VMAX, v))
        O.bodies[wall_top].state.vel = (0, 0, -v)  # v > 0: into the packing (down)
    if n % record_every != 0 and n != n_steps:
        return
    fx = 0.0
    for fid in facet_ids:
        fx += O.forces.f(fid, sync=True)[0]
    fn_sum = 0.0; nc = 0; spheres = set()
    if surface is not None:
        for i, fn, f_sphere in surface.contacts:
            fx -= f_sphere[0]; fn_sum += fn; nc += 1; spheres.add(i)
    for fid in facet_ids:
        for i in O.interactions.withBody(fid):
            if i.isReal:
                fn_sum += i.phys.normalForce.norm(); nc += 1; spheres.add(i.id2 if i.id1 == fid else i.id1)
    t = n * DT
    out.write("%.12g,%.12g,%.12g,%.12g,%.12g,%d,%d\n" % (t, SPEED * t, -fx, fn_sum, f_top / TOP_AREA, nc,
                                                      len(spheres)))
    out.flush()
    if n % (50 * record_every) == 0 or n == n_steps:
        print("@progress step=%d n_steps=%d displacement=%.4g pull_force=%.5g contacts=%d wall=%.0fs" % (
            n, n_steps, SPEED * t, -fx, nc, time.time() - wall_start))
        sys.stdout.flush()

runner.dead = False
if surface is not None:
    surface_runner.dead = False
O.run(n_steps, True)
out.close()
if args.rolling == "paper":  # check: the sphere pairs carry the paper's rolling numbers
    n_pairs = n_paper = 0
    for i in O.interactions:
        if i.phys is None or not i.phys.momentRotationLaw:
            continue
        rm = 0.5 * (i.geom.refR1 + i.geom.refR2)
        n_pairs += 1
        n_paper += abs(i.phys.kr / (BETA_R * rm * rm * i.phys.ks) - 1) < 1e-9 and abs(i.phys.maxRollPl - ETA_R * rm) < 1e-12
    print("twin: %d of %d sphere pairs with the paper's K_r and M_lim at the end" % (n_paper, n_pairs))
print("twin done: %d steps in %.0f s, pull force %.5g N at %.4g mm; %s" % (
    n_steps, time.time() - wall_start, float(np.loadtxt(args.out_csv, delimiter=",", skiprows=2)[-1, 2]),
    1e3 * SPEED * n_steps * DT, args.out_csv))
