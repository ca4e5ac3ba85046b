#!/usr/bin/env python3
"""Generate the two SYNTHETIC terrains of the NPS AUV simulator thesis (Magrino 1991, ch. III.C).

The thesis's own digitized grids are not available, so this script builds terrains that follow
its written descriptions (see terrains/README.md):

* harbor.asc -- Monterey Harbor boat basin, 1800 ft (east-west) x 1440 ft (north-south) on a
  30 ft grid: coast on the west/south, Municipal Wharf Two (south) and the U.S. Coast Guard
  Pier (north) as raised strips, depth 0 at the coastline to 45 ft in the north-east corner.
* bay.asc    -- Monterey Bay, 49 km (east-west) x 44.4 km (north-south) on a 200 m grid:
  crescent coast from Santa Cruz (north) to Pebble Beach (south), continental shelf, and the
  Monterey Canyon winding west from Moss Landing to more than 7000 ft (2134 m) deep.

Output: ESRI ASCII grids, elevation in metres, positive up, water surface at 0, local frame
with x east, y north, origin (xllcorner, yllcorner) = (0, 0) at the lower-left corner of the
lower-left cell.  First data line is the northernmost row.

Fully deterministic: fixed seeds, numpy's PCG64 generator only, no clock, no network.
Usage:  python3 terrains/generate.py            (writes next to this script)
        python3 terrains/generate.py OUTDIR
"""

import os
import sys

import numpy as np

HARBOR_SEED = 19930601  # any fixed integer; changing it changes the texture noise only
BAY_SEED = 19930602

FT = 0.3048  # metres per international foot


# --------------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------------

def smoothstep(t):
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def value_noise(x, y, rng, wavelength, octaves=5, persistence=0.5):
    """Fractal value noise at points (x, y) [m]; roughly in [-1, 1]. Deterministic for a rng."""
    total = np.zeros_like(x, dtype=np.float64)
    amp = 1.0
    norm = 0.0
    wl = float(wavelength)
    for _ in range(octaves):
        u = x / wl
        v = y / wl
        nu = int(np.floor(u.max())) + 2
        nv = int(np.floor(v.max())) + 2
        lattice = rng.random((nv + 1, nu + 1)) * 2.0 - 1.0
        i0 = np.floor(u).astype(np.int64)
        j0 = np.floor(v).astype(np.int64)
        fu = smoothstep(u - i0)
        fv = smoothstep(v - j0)
        a = lattice[j0, i0]
        b = lattice[j0, i0 + 1]
        c = lattice[j0 + 1, i0]
        d = lattice[j0 + 1, i0 + 1]
        total += amp * ((a * (1 - fu) + b * fu) * (1 - fv) + (c * (1 - fu) + d * fu) * fv)
        norm += amp
        amp *= persistence
        wl /= 2.0
    return total / norm


def catmull_rom(points, samples_per_segment=12):
    """Smooth open polyline through the given control points (uniform Catmull-Rom)."""
    p = np.asarray(points, dtype=np.float64)
    p = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out = []
    for k in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[k - 1], p[k], p[k + 1], p[k + 2]
        for t in np.linspace(0.0, 1.0, samples_per_segment, endpoint=False):
            t2, t3 = t * t, t * t * t
            out.append(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2
                              + (-p0 + 3 * p1 - 3 * p2 + p3) * t3))
    out.append(p[-2])
    return np.array(out)


def polyline_distance(x, y, line):
    """Distance from each point to an open polyline, and the arc length of the nearest point."""
    best = np.full(x.shape, np.inf)
    best_s = np.zeros(x.shape)
    s0 = 0.0
    for (ax, ay), (bx, by) in zip(line[:-1], line[1:]):
        dx, dy = bx - ax, by - ay
        seg2 = dx * dx + dy * dy
        t = np.clip(((x - ax) * dx + (y - ay) * dy) / seg2, 0.0, 1.0)
        px, py = ax + t * dx, ay + t * dy
        dist = np.hypot(x - px, y - py)
        closer = dist < best
        best = np.where(closer, dist, best)
        best_s = np.where(closer, s0 + t * np.sqrt(seg2), best_s)
        s0 += np.sqrt(seg2)
    return best, best_s, s0


def inside_polygon(x, y, poly):
    """Even-odd rule point-in-polygon test for arrays of points."""
    inside = np.zeros(x.shape, dtype=bool)
    n = len(poly)
    for k in range(n):
        ax, ay = poly[k]
        bx, by = poly[(k + 1) % n]
        crosses = (ay > y) != (by > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = ax + (y - ay) * (bx - ax) / (by - ay)
        inside ^= crosses & (x < xint)
    return inside


def cell_centres(ncols, nrows, cellsize):
    """Cell-centre coordinates; row 0 is the SOUTHERNMOST row here (flipped when written)."""
    xs = (np.arange(ncols) + 0.5) * cellsize
    ys = (np.arange(nrows) + 0.5) * cellsize
    return np.meshgrid(xs, ys)


def write_asc(path, elev_south_first, cellsize):
    nrows, ncols = elev_south_first.shape
    z = np.round(elev_south_first[::-1], 2)  # first line = northernmost row
    z[z == 0.0] = 0.0  # no "-0.00"
    with open(path, "w", newline="\n") as f:
        f.write(f"ncols {ncols}\n")
        f.write(f"nrows {nrows}\n")
        f.write("xllcorner 0\n")
        f.write("yllcorner 0\n")
        f.write(f"cellsize {cellsize:g}\n")
        f.write("NODATA_value -9999\n")
        for row in z:
            f.write(" ".join(f"{v:.2f}" for v in row) + "\n")


# --------------------------------------------------------------------------------------------
# Monterey Harbor boat basin
# --------------------------------------------------------------------------------------------

def make_harbor():
    cs = 30 * FT  # 9.144 m
    ncols, nrows = 1800 // 30, 1440 // 30  # 60 east-west, 48 north-south
    W, H = ncols * cs, nrows * cs  # 548.64 m x 438.91 m
    X, Y = cell_centres(ncols, nrows, cs)
    rng = np.random.default_rng(HARBOR_SEED)

    # Coastline from the north edge (near the Coast Guard Pier root) south along the west side,
    # then curving east along the south side (Wharf Two root, Del Monte beach) to the east edge.
    coast = catmull_rom([(55, H + 40), (70, H), (85, 380), (102, 300), (128, 220),
                         (168, 150), (225, 108), (310, 84), (410, 72), (490, 62), (W, 56),
                         (W + 40, 54)])
    # Land = region west/south of the coast line (closed around the south-west corner).
    land_poly = np.vstack([coast, [(W + 40, -40), (-40, -40), (-40, H + 40)]])
    land = inside_polygon(X, Y, land_poly)
    dist, _, _ = polyline_distance(X, Y, coast)
    n_fine = value_noise(X, Y, rng, wavelength=160.0, octaves=4)
    n_tex = value_noise(X, Y, rng, wavelength=90.0, octaves=4)

    # Water: 0 at the coast, deepening with distance from shore and towards the north-east.
    t_ne = 0.5 * (X / W + Y / H)  # 0 at south-west, 1 at north-east
    shape = (1.0 - np.exp(-dist / 160.0)) * (0.55 + 0.45 * t_ne)
    # Texture: a few per cent of the depth, fading out at the shore and at the north-east
    # corner, so that the deepest cell stays in the corner.
    corner = np.hypot(W - X, H - Y)
    shape = shape * (1.0 + 0.05 * n_fine * smoothstep(dist / 40.0) * smoothstep(corner / 120.0))
    depth_max = 45 * FT  # 13.716 m
    depth = depth_max * shape / shape.max()
    water_elev = -depth

    # Land: rises gently inland to about 20 m (Monterey's waterfront and the hill behind it).
    land_elev = 26.0 * (1.0 - np.exp(-dist / 150.0)) * (1.0 + 0.15 * n_tex)
    land_elev += 1.5 * smoothstep(dist / 25.0) * n_fine

    elev = np.where(land, land_elev, water_elev)

    # Piers: narrow solid strips whose deck stands 3 m above the water surface.
    deck = 3.0

    def strip(p, q, half_width):
        d, _, _ = polyline_distance(X, Y, np.array([p, q], dtype=np.float64))
        return d <= half_width

    # Municipal Wharf Two: from the south shore straight out to the north, with a T head.
    wharf2 = strip((380.0, 60.0), (380.0, 262.0), 0.8 * cs) | strip((350.0, 262.0), (410.0, 262.0), 0.6 * cs)
    # U.S. Coast Guard Pier / breakwater: from the north-west shore out to the east-north-east.
    cg_pier = strip((80.0, 372.0), (300.0, 418.0), 0.8 * cs)
    piers = (wharf2 | cg_pier) & ~land
    elev = np.where(piers, deck, elev)
    return elev, cs, dict(land=land, piers=piers)


# --------------------------------------------------------------------------------------------
# Monterey Bay
# --------------------------------------------------------------------------------------------

# Local frame for the bay: x east (x = 49 km at longitude BAY_LON_E), y north from latitude
# BAY_LAT_S; a flat equirectangular approximation, good enough for a synthetic terrain.
BAY_LAT_S = 36.585
BAY_LON_E = -121.70
BAY_KM_PER_DEG_LAT = 111.0
BAY_KM_PER_DEG_LON = 111.32 * np.cos(np.radians(36.78))


def lonlat_to_xy(points, width_m):
    pts = []
    for lat, lon in points:
        x = width_m + (lon - BAY_LON_E) * BAY_KM_PER_DEG_LON * 1000.0
        y = (lat - BAY_LAT_S) * BAY_KM_PER_DEG_LAT * 1000.0
        pts.append((x, y))
    return pts


def make_bay():
    cs = 200.0
    ncols, nrows = 49000 // 200, 44400 // 200  # 245 east-west, 222 north-south
    W, H = ncols * cs, nrows * cs
    X, Y = cell_centres(ncols, nrows, cs)
    rng = np.random.default_rng(BAY_SEED)

    # Approximate coast (lat, lon), north-west to south-west, following the real crescent loosely.
    coast_ll = [
        (37.02, -122.23),   # beyond the north edge, towards Davenport
        (36.985, -122.14),
        (36.960, -122.085),  # Wilder Ranch
        (36.952, -122.045),  # Natural Bridges
        (36.951, -122.025),  # Lighthouse Point, Santa Cruz
        (36.962, -122.000),  # Santa Cruz harbor
        (36.970, -121.955),  # Capitola
        (36.966, -121.905),  # Seacliff / Aptos
        (36.935, -121.865),  # Manresa
        (36.890, -121.835),  # Sunset beach
        (36.850, -121.812),  # Pajaro river mouth
        (36.805, -121.790),  # Moss Landing
        (36.750, -121.800),  # Salinas river mouth
        (36.690, -121.812),  # Marina
        (36.645, -121.828),  # Fort Ord dunes
        (36.615, -121.852),  # Sand City
        (36.603, -121.888),  # Monterey harbor
        (36.618, -121.902),  # Cannery Row
        (36.626, -121.916),  # Lovers Point, Pacific Grove
        (36.637, -121.934),  # Point Pinos
        (36.620, -121.942),  # Asilomar
        (36.604, -121.962),  # Point Joe
        (36.585, -121.975),  # Cypress Point, Pebble Beach
        (36.55, -121.975),  # beyond the south edge
    ]
    coast = catmull_rom(lonlat_to_xy(coast_ll, W), samples_per_segment=10)
    land_poly = np.vstack([coast, [(W + 20000, -20000), (W + 20000, H + 20000)]])
    land = inside_polygon(X, Y, land_poly)
    dist, _, _ = polyline_distance(X, Y, coast)

    n_big = value_noise(X, Y, rng, wavelength=12000.0, octaves=5)
    n_tex = value_noise(X, Y, rng, wavelength=4000.0, octaves=4)

    # ---- Sea floor: shelf 0..~150 m deepening from shore, then the slope towards the west.
    shelf = 150.0 * (1.0 - np.exp(-dist / 9000.0))
    shelf *= 1.0 + 0.08 * n_big
    shelf += 10.0 * n_tex * smoothstep(dist / 3000.0)
    # Shelf break: the floor drops off towards the open ocean in the west.  The break runs a
    # little west of north-south (it lies further offshore in the north), wanders with the
    # noise, and the slope is steeper outside the peninsula (south-west) than off Santa Cruz.
    u = X + 0.18 * (Y - 0.5 * H) + 1500.0 * n_big
    west = np.clip((12000.0 - u) / 12000.0, 0.0, None)
    slope_drop = (west ** 2) * (520.0 + 220.0 * (1.0 - Y / H)) * (1.0 + 0.1 * n_tex)
    sea_depth = shelf + slope_drop

    # ---- Monterey Canyon: winding channel from Moss Landing west to the west edge.
    canyon_ll = [
        (36.800, -121.795),  # head, off Moss Landing harbor
        (36.795, -121.830),
        (36.782, -121.868),
        (36.792, -121.905),
        (36.775, -121.945),
        (36.745, -121.965),  # the big southern meander
        (36.725, -121.995),
        (36.735, -122.040),
        (36.758, -122.080),
        (36.745, -122.125),
        (36.715, -122.165),
        (36.700, -122.210),
        (36.695, -122.260),  # beyond the west edge
    ]
    canyon = catmull_rom(lonlat_to_xy(canyon_ll, W), samples_per_segment=16)
    dcan, scan, Lcan = polyline_distance(X, Y, canyon)
    dcan = np.maximum(dcan + 350.0 * n_tex, 0.0)  # irregular canyon walls
    # Along-channel floor depth: shallow at the head, ~1000 m mid-bay, ~2300 m at the west edge.
    s_edge = Lcan * 0.97
    frac = np.clip(scan / s_edge, 0.0, 1.0)
    floor_depth = 30.0 + 2270.0 * frac ** 1.35
    half_width = 700.0 + 3300.0 * frac  # canyon gets wider offshore
    g = 1.0 - smoothstep(dcan / half_width)  # 1 on the thalweg, 0 at the rim
    g = g ** 1.5
    canyon_depth = sea_depth * (1.0 - g) + floor_depth * g
    # Soquel Canyon: a tributary winding down from the north-east shelf into the main canyon,
    # its floor meeting the main canyon's floor at the junction.
    soquel = catmull_rom(lonlat_to_xy([(36.905, -121.900), (36.875, -121.925),
                                       (36.848, -121.918), (36.815, -121.930),
                                       (36.792, -121.922)], W), 16)
    dsoq, ssoq, Lsoq = polyline_distance(X, Y, soquel)
    dsoq = np.maximum(dsoq + 200.0 * n_tex, 0.0)
    _, s_junction, _ = polyline_distance(soquel[-1:, 0], soquel[-1:, 1], canyon)
    junction_depth = 30.0 + 2270.0 * min(1.0, s_junction[0] / s_edge) ** 1.35
    fsoq = np.clip(ssoq / Lsoq, 0.0, 1.0)
    soq_floor = 90.0 + (junction_depth - 90.0) * fsoq ** 1.5
    gs = (1.0 - smoothstep(dsoq / (500.0 + 1000.0 * fsoq))) ** 1.5
    soq_depth = sea_depth * (1.0 - gs) + soq_floor * gs
    sea_depth = np.maximum(sea_depth, np.maximum(canyon_depth, soq_depth))
    # Keep the canyon head from cutting into land and leave 0 at the shoreline.
    sea_depth *= np.minimum(1.0, dist / 500.0)
    sea_elev = -sea_depth

    # ---- Land: Santa Cruz Mountains in the north, low Pajaro/Salinas lowlands around Moss
    # Landing, Fort Ord hills, and the Monterey Peninsula hills in the south-west.
    lx, ly = np.array(lonlat_to_xy([(36.805, -121.79)], W)[0])
    lowland = np.exp(-((X - lx) ** 2 + (Y - ly) ** 2) / (2 * 9000.0 ** 2))
    north = smoothstep((Y - 36000.0) / 8000.0)
    px, py = np.array(lonlat_to_xy([(36.595, -121.925)], W)[0])
    peninsula = np.exp(-((X - px) ** 2 + (Y - py) ** 2) / (2 * 5000.0 ** 2))
    relief = 120.0 + 250.0 * north + 150.0 * peninsula - 100.0 * lowland
    land_elev = relief * (1.0 - np.exp(-dist / 4000.0)) * (1.0 + 0.35 * n_big)
    land_elev += 25.0 * n_tex * smoothstep(dist / 1000.0)
    land_elev = np.maximum(land_elev, 0.5)

    elev = np.where(land, land_elev, sea_elev)
    return elev, cs, dict(land=land, canyon=canyon)


def main():
    outdir = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    for name, maker in (("harbor.asc", make_harbor), ("bay.asc", make_bay)):
        elev, cs, _ = maker()
        path = os.path.join(outdir, name)
        write_asc(path, elev, cs)
        r, c = np.unravel_index(np.argmin(elev), elev.shape)
        print(f"{name}: {elev.shape[1]} x {elev.shape[0]} cells of {cs:g} m, "
              f"min {elev.min():.2f} m at col {c} row-from-south {r}, max {elev.max():.2f} m, "
              f"land {np.mean(elev > 0) * 100:.1f} %")


if __name__ == "__main__":
    main()
