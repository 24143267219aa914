"""Average stress of the soil in slabs along the box, from a DEM snapshot.

The Love-Weber average over a volume V: sigma_ij = (1 / V) sum_c f_i l_j over
the grain-grain contacts c whose branch centre lies in V, with f = F_N n + F_T
the force on the second grain and l = n (r1 + r2 - overlap) the branch vector
from the first to the second (the same sum as contact_stress in
dem_solver/src/scenes/packing_generator.cpp); compression positive; V is the slab of
soil (the box less the pipe). Contacts with the walls and the pipe are not in
the snapshot's list, so the slab stress misses their part: about one grain
radius of each wall's branch, a fraction r / H of the vertical stress at the
floor and the top each (H the box height).

Why it is in the report: the box's walls are frictionless, so the front wall
(x = x_max) is the only support against the soil's axial drag, and the axial
stress near the front must reach about F / A (pull force over the box
section). Beside the vertical stress held by the surcharge it shows how far
the soil near the front is pushed towards a passive state, and the lateral
stress it raises there on the pipe's springline.
"""
import numpy as np


def slab_stresses(snap, box_lower, box_upper, pipe_radius=0.0, n_slabs=8):
    """sigma_xx, sigma_yy, sigma_zz (Pa) of the contacts in n_slabs equal slabs
    of the box along x, averaged over the soil: the box section less the
    pipe's (pipe_radius, m; the pipe along x through the whole box). A dict of
    arrays x_centre, xx, yy, zz."""
    edges = np.linspace(box_lower[0], box_upper[0], n_slabs + 1)
    radius = snap["radius"]
    slots = snap["slots"]
    normal = snap["contact_normal"]
    branch = normal * (radius[slots[:, 0]] + radius[slots[:, 1]] - snap["overlap"])[:, None]
    force = snap["normal_force"][:, None] * normal + snap["shear_force"]
    centre_x = snap["position"][slots].mean(axis=1)[:, 0]
    section = (box_upper[1] - box_lower[1]) * (box_upper[2] - box_lower[2]) - np.pi * pipe_radius ** 2
    out = {"x_centre": 0.5 * (edges[:-1] + edges[1:]), "xx": [], "yy": [], "zz": []}
    for a, b in zip(edges[:-1], edges[1:]):
        inside = (centre_x >= a) & (centre_x < b)
        volume = (b - a) * section
        for k, name in enumerate(("xx", "yy", "zz")):
            out[name].append(float(np.sum(force[inside, k] * branch[inside, k]) / volume))
    for name in ("xx", "yy", "zz"):
        out[name] = np.array(out[name])
    return out


def box_of(snap):
    """The soil's extent: grain centres +- radius (the walls are where the
    outermost grains touch them)."""
    p, r = snap["position"], snap["radius"]
    return (p - r[:, None]).min(axis=0), (p + r[:, None]).max(axis=0)


def has_contact_vectors(snap):
    """Whether the snapshot holds what slab_stresses needs (older ones do not)."""
    return all(snap.get(key) is not None for key in ("contact_normal", "shear_force", "overlap"))
