/* order/voronoi_cgal.cpp -- Voronoi cells of an x-y periodic bed with a base and a cut
 * top, as the dual of CGAL's Delaunay_triangulation_3.  The only C++ file of granwave.
 *
 * Geometry (docs/VORONOI.md).  CGAL has no x-y-only periodic triangulation, so the
 * real centres are triangulated together with image points that carry their original ids:
 * x-y periodic images, mirror images across the base z = 0 and across the top plane
 * z = ztop.  The bisector of a centre and its own mirror is exactly the plane, so the base
 * and top become cell faces with no clipping code, and for points inside the cut box the
 * mirrors never beat the originals, so the cells inside the box are the true ones.
 *
 * Images are only inserted within a layer around the box, its width kept separately for
 * the sides, below the base and above the top.  A Delaunay tetrahedron is certainly part
 * of the triangulation of the infinite image set when no image lies inside its
 * circumsphere.  Every image in the layer is inserted; those of a pool layer kPool times
 * as wide are kept in a grid instead.  After triangulating, the circumspheres of all
 * tetrahedra touching a real vertex are checked: one that leaves the layer has the pool
 * points inside it inserted (a few loose cells at the base and the top reach far, the
 * bulk does not), and the check is repeated; one that leaves the pool layer widens the
 * halo (the triangulation is incremental).  Dense beds need one pass and a handful of
 * pool points; a few spheres in a wide box need widenings.
 *
 * Large beds are triangulated in slabs, cut across the longest extent of the bed: a wide
 * bed into columns across x (or y), whose margins are only the bed's height times its
 * depth, a tall one into horizontal slabs.  A slab owns the centres with coordinates in
 * [c0, c1) along its axis and inserts, besides their images, every centre and image
 * within a margin beyond c0 and c1; the check above then counts its widths from c0 and
 * c1 instead of the box's sides (or the base and the top plane), so every owned cell is
 * exactly the one of the whole bed.  Only owned cells are summed; their results are kept
 * in the spatial order, compactly, and the triangulation is freed before the next slab.
 * The boundaries are at quantiles of the coordinates.  Threads run slabs at once; every
 * slab starts from the same halo and the sums never depend on addresses, so the cells
 * are bit-identical whatever thread runs a slab and however many run (for one slab count,
 * which depends on the thread count only from 10 000 spheres to 25 000 per thread).
 *
 * Faces are summed tetrahedron by tetrahedron: each contributes one fan triangle to the
 * polygon of each of its six edges, the polygon's order coming exactly from the cells'
 * positive orientation.  That walks the cells in memory order, which is several times
 * faster than circulating around every Delaunay edge; each cell keeps its circumcentre,
 * which its neighbours read, and those of cells a few ahead are prefetched.
 *
 * Kernel: exact predicates, inexact constructions (Epick).  Cospherical points (fcc's
 * octahedral holes; any two centres with their mirrors, since a sphere through a point
 * and its mirror is centred on the plane) are split by CGAL's symbolic perturbation into tetrahedra whose
 * circumcentres coincide, which leaves zero-area Delaunay edges: they become faces of area
 * ~1e-17 that the relative face threshold keeps out of the neighbour counts.
 */
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <new>
#include <string>
#include <utility>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "gw_order.h"

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_vertex_base_with_info_3<uint64_t, K> Vb;
typedef CGAL::Delaunay_triangulation_cell_base_3<K> Dcb;
/* A cell's circumcentre, kept in the cell: the face sums read it from the neighbours, and
 * one load from a neighbouring cell is cheaper than that plus one from a separate array. */
struct CellCc {
  K::Point_3 o; /* NaN unless the cell touches an owned vertex */
  bool on() const
  {
    return !std::isnan(o.x());
  }
};
typedef CGAL::Triangulation_cell_base_with_info_3<CellCc, K, Dcb> Cb;
typedef CGAL::Triangulation_data_structure_3<Vb, Cb> Tds;
typedef CGAL::Delaunay_triangulation_3<K, Tds> DT;
typedef K::Point_3 Point;

const double kPi = 3.14159265358979323846;

/* Image code of a vertex: original index, periodic shift and mirror (0 none, 1 base, 2 top). */
struct Image {
  long id;
  int sx, sy, mz;
};

uint64_t encode(long id, int sx, int sy, int mz)
{
  return (uint64_t)id | ((uint64_t)(sx + 128) << 32) | ((uint64_t)(sy + 128) << 40) |
         ((uint64_t)mz << 48);
}

Image decode(uint64_t c)
{
  Image im;
  im.id = (long)(c & 0xffffffffu);
  im.sx = (int)((c >> 32) & 0xff) - 128;
  im.sy = (int)((c >> 40) & 0xff) - 128;
  im.mz = (int)((c >> 48) & 0xff);
  return im;
}

/* Widths of the image layer: around the sides, below and above the slab's planes. */
struct Halo {
  double side, base, top;
};

/* One slab of the bed, cut across x, y or z: the spheres it owns, a range of the spatial
 * order. */
struct Slab {
  size_t k0, k1;       /* owned spheres k0 .. k1 - 1 */
  double cmin, cmax;   /* lowest and highest owned centre along the cut axis */
  double lo[3], hi[3]; /* the planes its layer widths count from: the box's sides, the base
                          and the top plane, or its own boundaries along the cut axis */
};

/* The box, the centres wrapped into it, the slab being triangulated and its halo. */
struct Geometry {
  size_t n;
  double lx, ly, ztop;
  int axis; /* the slabs are cut across x (0), y (1) or z (2) */
  Halo halo;
  const double *pos;              /* n x 3, wrapped, in spatial order */
  const size_t *orig;             /* n, the frame's index of each sphere in that order */
  const std::vector<Slab> *slabs; /* all slabs, bottom up */
  Slab slab;                      /* the one being triangulated */
  uint64_t own0, own1;            /* image codes of its own centres are [own0, own1) */
};

/* True when image code c is a centre owned by the slab being triangulated. */
bool is_owned(const Geometry &g, uint64_t c)
{
  return c >= g.own0 && c < g.own1;
}

/* True when (x, y, z) lies in the slab's layer: the box, and its planes, widened by h. */
bool in_halo(const Geometry &g, const Halo &h, double x, double y, double z)
{
  const Slab &s = g.slab;
  return x >= s.lo[0] - h.side && x <= s.hi[0] + h.side && y >= s.lo[1] - h.side &&
         y <= s.hi[1] + h.side && z >= s.lo[2] - h.base && z <= s.hi[2] + h.top;
}

typedef std::vector<std::pair<Point, uint64_t>> Points;

/* The pool layer of a halo h: kPool times as wide.  Its points are not inserted but looked up,
 * and inserted only when a circumsphere of an owned cell holds one. */
const double kPool = 2.5; /* the pool layer is this much wider than the halo */
Halo pool_of(const Halo &h)
{
  return Halo{kPool * h.side, kPool * h.base, kPool * h.top};
}

/* Sort image (x, y, z) of code c: into pts when it lies in the layer of g.halo but not in
 * that of hold (nullptr: none), else into pool when that is given and it lies in the
 * pool layer. */
void add_point(const Geometry &g, const Halo *hold, double x, double y, double z, uint64_t c,
               Points &pts, Points *pool)
{
  if (in_halo(g, g.halo, x, y, z)) {
    if (!(hold && in_halo(g, *hold, x, y, z))) {
      pts.push_back(std::make_pair(Point(x, y, z), c));
    }
  } else if (pool && in_halo(g, pool_of(g.halo), x, y, z)) {
    pool->push_back(std::make_pair(Point(x, y, z), c));
  }
}

/* Centre i and every image of it, through add_point. */
void add_images(const Geometry &g, const Halo *hold, long i, Points &pts, Points *pool)
{
  const double *p = g.pos + 3 * i;
  const Halo h = pool ? pool_of(g.halo) : g.halo;
  add_point(g, hold, p[0], p[1], p[2], encode(i, 0, 0, 0), pts, pool);
  int kx = (int)std::ceil(h.side / g.lx), ky = (int)std::ceil(h.side / g.ly);
  double zs[3] = {p[2], -p[2], 2.0 * g.ztop - p[2]};
  for (int mz = 0; mz < 3; mz++) {
    // most centres of a thin slab's neighbours have no image in it at all
    if (zs[mz] < g.slab.lo[2] - h.base || zs[mz] > g.slab.hi[2] + h.top) {
      continue;
    }
    for (int sy = -ky; sy <= ky; sy++) {
      double y = p[1] + sy * g.ly;
      for (int sx = -kx; sx <= kx; sx++) {
        if (sx || sy || mz) {
          add_point(g, hold, p[0] + sx * g.lx, y, zs[mz], encode(i, sx, sy, mz), pts, pool);
        }
      }
    }
  }
}

/* True when some image of slab t's centres (itself, a mirror or a periodic image) can lie
 * in [lo, hi] along the cut axis. */
bool reaches(const Geometry &g, const Slab &t, double lo, double hi, double side)
{
  if (g.axis == 2) {
    return (t.cmax >= lo && t.cmin <= hi) || (-t.cmin >= lo && -t.cmax <= hi) ||
           (2.0 * g.ztop - t.cmin >= lo && 2.0 * g.ztop - t.cmax <= hi);
  }
  double l = g.axis ? g.ly : g.lx;
  int k = (int)std::ceil(side / l);
  for (int sh = -k; sh <= k; sh++) {
    if (t.cmax + sh * l >= lo && t.cmin + sh * l <= hi) {
      return true;
    }
  }
  return false;
}

/* Insert the centres and images between halo hold and g.halo (hold nullptr: none yet),
 * looking only at the slabs that can have images in the layer; put those of the pool
 * layer beyond into pool (nullptr: none). */
void insert_shell(const Geometry &g, const Halo *hold, DT &dt, Points *pool)
{
  int a = g.axis;
  const Halo h = pool ? pool_of(g.halo) : g.halo;
  double lo = g.slab.lo[a] - (a == 2 ? h.base : h.side);
  double hi = g.slab.hi[a] + (a == 2 ? h.top : h.side);
  size_t m = g.slab.k1 - g.slab.k0;
  Points pts;
  pts.reserve(!hold ? m + m / 4 : m / 8);
  for (const Slab &t : *g.slabs) {
    if (reaches(g, t, lo, hi, h.side)) {
      for (size_t k = t.k0; k < t.k1; k++) {
        add_images(g, hold, (long)k, pts, pool);
      }
    }
  }
  dt.insert(pts.begin(), pts.end());
}

/* The points of the pool layer in a grid of cubes, to find those inside a sphere. */
struct Pool {
  Points pts;                  /* bucketed by cube after build */
  std::vector<uint32_t> start; /* cube c holds pts[start[c] .. start[c + 1]) */
  std::vector<char> taken;     /* already inserted */
  double lo[3], cube;
  long dim[3];

  long index(const double *x, int a) const
  {
    return std::min(dim[a] - 1, std::max(0L, (long)std::floor((x[a] - lo[a]) / cube)));
  }
  void build()
  {
    cube = 1.5;
    double hi[3];
    for (int a = 0; a < 3; a++) {
      lo[a] = INFINITY;
      hi[a] = -INFINITY;
    }
    for (const auto &p : pts) {
      for (int a = 0; a < 3; a++) {
        lo[a] = std::fmin(lo[a], p.first[a]);
        hi[a] = std::fmax(hi[a], p.first[a]);
      }
    }
    for (int a = 0; a < 3; a++) {
      dim[a] = pts.empty() ? 1 : std::max(1L, (long)std::ceil((hi[a] - lo[a]) / cube + 1e-9));
    }
    std::vector<uint32_t> cell(pts.size());
    start.assign((size_t)(dim[0] * dim[1] * dim[2]) + 1, 0);
    for (size_t k = 0; k < pts.size(); k++) {
      double x[3] = {pts[k].first.x(), pts[k].first.y(), pts[k].first.z()};
      cell[k] = (uint32_t)((index(x, 2) * dim[1] + index(x, 1)) * dim[0] + index(x, 0));
      start[cell[k] + 1]++;
    }
    for (size_t c = 1; c < start.size(); c++) {
      start[c] += start[c - 1];
    }
    Points sorted(pts.size());
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t k = 0; k < pts.size(); k++) {
      sorted[fill[cell[k]]++] = pts[k];
    }
    pts.swap(sorted);
    taken.assign(pts.size(), 0);
  }
  /* Move the points not yet taken inside or on the sphere (o, r) into out. */
  void take(const Point &o, double r, Points &out)
  {
    if (pts.empty()) {
      return;
    }
    double c[3] = {o.x(), o.y(), o.z()}, lo3[3], hi3[3];
    long i0[3], i1[3];
    for (int a = 0; a < 3; a++) {
      lo3[a] = c[a] - r;
      hi3[a] = c[a] + r;
      i0[a] = index(lo3, a);
      i1[a] = index(hi3, a);
    }
    // a point on the sphere is taken too: cospherical points cannot spoil a cell, but an
    // inexact test could miss one just inside
    double r2 = r * r * (1.0 + 1e-9);
    for (long z = i0[2]; z <= i1[2]; z++) {
      for (long y = i0[1]; y <= i1[1]; y++) {
        size_t row = (size_t)((z * dim[1] + y) * dim[0]);
        for (size_t k = start[row + (size_t)i0[0]]; k < start[row + (size_t)i1[0] + 1]; k++) {
          if (!taken[k] && CGAL::squared_distance(o, pts[k].first) <= r2) {
            taken[k] = 1;
            out.push_back(pts[k]);
          }
        }
      }
    }
  }
};

/* The vertex of every owned sphere; a sphere without one coincides with another. */
gw_status real_vertices(const Geometry &g, DT &dt, std::vector<DT::Vertex_handle> &vh)
{
  size_t k0 = g.slab.k0;
  vh.assign(g.slab.k1 - k0, DT::Vertex_handle());
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    if (is_owned(g, v->info())) {
      vh[(size_t)decode(v->info()).id - k0] = v;
    }
  }
  for (size_t k = 0; k < vh.size(); k++) {
    if (vh[k] == DT::Vertex_handle()) {
      const double *p = g.pos + 3 * (k0 + k);
      long j = decode(dt.nearest_vertex(Point(p[0], p[1], p[2]))->info()).id;
      return gw_error(GW_ERR_ARG, "spheres %zu and %zu have the same centre (%g, %g, %g)",
                      g.orig[k0 + k], g.orig[(size_t)j], p[0], p[1], p[2]);
    }
  }
  return GW_OK;
}

/* True when some vertex of cell c is an owned centre. */
bool touches_owned(const Geometry &g, const DT::Cell_handle &c)
{
  for (int k = 0; k < 4; k++) {
    if (is_owned(g, c->vertex(k)->info())) {
      return true;
    }
  }
  return false;
}

/* Circumcentres of the cells around owned vertices (indexed by cell info) and the halo
 * they need: how far their circumspheres reach out of the box and the slab's planes on
 * each side; infinity if an owned vertex is on the hull. */
Halo circumcentres(const Geometry &g, DT &dt, std::vector<std::pair<Point, double>> &out)
{
  Halo need = {0.0, 0.0, 0.0};
  out.clear();
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) {
    c->info().o = Point(NAN, NAN, NAN);
    if (dt.is_infinite(c)) {
      if (touches_owned(g, c)) {
        need.side = need.base = need.top = INFINITY;
      }
      continue;
    }
    if (!touches_owned(g, c)) {
      continue;
    }
    Point o = dt.dual(c);
    double r = std::sqrt(CGAL::squared_distance(o, c->vertex(0)->point()));
    const Slab &s = g.slab;
    double side[4] = {s.lo[0] - (o.x() - r), o.x() + r - s.hi[0], s.lo[1] - (o.y() - r),
                      o.y() + r - s.hi[1]};
    double dside = std::fmax(std::fmax(side[0], side[1]), std::fmax(side[2], side[3]));
    double dbase = r - o.z() + s.lo[2], dtop = o.z() + r - s.hi[2];
    need.side = std::fmax(need.side, dside);
    need.base = std::fmax(need.base, dbase);
    need.top = std::fmax(need.top, dtop);
    if (dside > g.halo.side || dbase > g.halo.base || dtop > g.halo.top) {
      out.push_back(std::make_pair(o, r));
    }
    c->info().o = o;
  }
  return need;
}

/* One face of an owned cell while it is summed: the neighbouring vertex's image code
 * (unique per vertex) and the area so far. */
struct Slot {
  uint64_t w;
  double area;
};

/* Face accumulators of a slab's own spheres, each with room for exactly its faces: an
 * owned vertex is inside the triangulation, the cells around it tile a sphere, and
 * Euler's formula on that sphere gives its Delaunay edges as 2 + (its cells) / 2. */
struct FaceSums {
  std::vector<uint32_t> start; /* m + 1: sphere k's faces are slot[start[k] .. start[k + 1]) */
  std::vector<Slot> slot;
  std::vector<uint32_t> count; /* m, slots used */
  std::vector<double> vol;     /* m, cell volumes: pyramids on the faces, apex at the centre */
  bool full = false;           /* a face found no room (cannot happen; reported, not written) */
  void add(long i, uint64_t w, double a, double h)
  {
    size_t k = (size_t)i;
    uint32_t &c = count[k];
    vol[k] += a * h / 3.0;
    Slot *s = &slot[start[k]];
    for (uint32_t j = 0; j < c; j++) {
      if (s[j].w == w) {
        s[j].area += a;
        return;
      }
    }
    if (c == start[k + 1] - start[k]) {
      full = true;
      return;
    }
    s[c].w = w;
    s[c++].area = a;
  }
};

/* sign of the permutation (a, b, c, d) of (0, 1, 2, 3) */
int parity(int a, int b, int c, int d)
{
  int p[4] = {a, b, c, d}, inv = 0;
  for (int i = 0; i < 4; i++) {
    for (int j = i + 1; j < 4; j++) {
      inv += p[i] > p[j];
    }
  }
  return inv % 2 ? -1 : 1;
}

/* Which neighbour follows cell c counterclockwise about edge (ia -> ib): the polygon of a
 * Voronoi face is the circumcentres of the cells around its edge, and CGAL's finite cells
 * are positively oriented, so the turning sense follows from the index permutation alone,
 * exactly, with no geometric test.  Returns the index of the facet to cross. */
int next_facet(int ia, int ib, int ix, int iy)
{
  // orientation(a, x, y, b) > 0 means y is counterclockwise of x about a -> b, so the
  // next cell lies across the facet (a, b, y), opposite x
  return parity(ia, ix, iy, ib) > 0 ? ix : iy;
}

/* Add cell c's part of the areas of the faces dual to its six edges (fan from vertex a). */
void cell_face_parts(const Geometry &g, const DT::Cell_handle &c, FaceSums &fs)
{
  static const int edges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                  {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  // the vertices once: the stores into fs would otherwise make every edge reload them
  const Point *pt[4];
  uint64_t code[4];
  bool own[4];
  for (int k = 0; k < 4; k++) {
    DT::Vertex_handle v = c->vertex(k);
    pt[k] = &v->point();
    code[k] = v->info();
    own[k] = is_owned(g, code[k]);
  }
  const Point &o = c->info().o;
  long k0 = (long)g.slab.k0;
  for (const int *e : edges) {
    int ia = e[0], ib = e[1];
    if (!own[ia] && !own[ib]) {
      continue;
    }
    // every cell around an edge must turn the same way and fan from the same end: take
    // the edge from the vertex with the lower image code (unique; not the address, which
    // depends on the allocator, so on the thread, and would change the sums' last bits)
    if (code[ib] < code[ia]) {
      std::swap(ia, ib);
    }
    const Point &pa = *pt[ia];
    const Point &q = c->neighbor(next_facet(ia, ib, e[2], e[3]))->info().o;
    K::Vector_3 n = *pt[ib] - pa;
    double len = std::sqrt(n.squared_length());
    double part = 0.5 * (CGAL::cross_product(o - pa, q - pa) * n) / len;
    if (own[ia]) {
      fs.add(decode(code[ia]).id - k0, code[ib], part, 0.5 * len);
    }
    if (own[ib]) {
      fs.add(decode(code[ib]).id - k0, code[ia], part, 0.5 * len);
    }
  }
}

/* Room for each owned sphere's faces, from the cells around it. */
void size_faces(const Geometry &g, const DT &dt, size_t m, FaceSums &fs)
{
  std::vector<uint32_t> cells(m, 0);
  long k0 = (long)g.slab.k0;
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    if (!c->info().on()) {
      continue;
    }
    for (int k = 0; k < 4; k++) {
      uint64_t code = c->vertex(k)->info();
      if (is_owned(g, code)) {
        cells[(size_t)(decode(code).id - k0)]++;
      }
    }
  }
  fs.start.resize(m + 1);
  fs.start[0] = 0;
  for (size_t k = 0; k < m; k++) {
    fs.start[k + 1] = fs.start[k] + 2 + cells[k] / 2;
  }
  fs.slot.resize(fs.start[m]);
  fs.count.assign(m, 0);
  fs.vol.assign(m, 0.0);
}

/* Sum the faces cell by cell over the tetrahedra, which walks memory in order. */
gw_status collect_faces(const Geometry &g, const DT &dt, size_t m, FaceSums &fs)
{
  size_faces(g, dt, m, fs);
  // the neighbours' circumcentres are scattered over the cells: fetch those of the cell
  // a few ahead while this one is summed
  const int ahead = 4;
  auto next = dt.finite_cells_begin();
  for (int k = 0; k < ahead && next != dt.finite_cells_end(); k++) {
    ++next;
  }
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    if (next != dt.finite_cells_end()) {
      for (int k = 0; k < 4; k++) {
        __builtin_prefetch(&next->neighbor(k)->info());
      }
      ++next;
    }
    if (c->info().on()) {
      cell_face_parts(g, c, fs);
    }
  }
  if (fs.full) {
    return gw_error(GW_ERR_NUMERIC, "voronoi: a cell has more faces than its Delaunay edges");
  }
  return GW_OK;
}

/* The faces of owned sphere k (counted from the slab's first). */
const Slot *faces_of(const FaceSums &fs, size_t k, size_t *m)
{
  *m = fs.count[k];
  return &fs.slot[fs.start[k]];
}

/* The face towards the vertex of image code w, neighbours named by frame index. */
gw_vface make_face(const Geometry &g, uint64_t w, double area)
{
  Image ib = decode(w);
  gw_vface f;
  f.area = std::fabs(area); // a degenerate face may sum to -1e-17
  // a mirror can only share a (non-degenerate) face with its own original: the plane
  f.nb = ib.mz == 0 ? (int32_t)g.orig[(size_t)ib.id] : (ib.mz == 1 ? GW_VOR_BASE : GW_VOR_TOP);
  f.sx = (int16_t)(ib.mz ? 0 : ib.sx);
  f.sy = (int16_t)(ib.mz ? 0 : ib.sy);
  return f;
}

/* A cell's results in the spatial order, until all slabs are done. */
struct CellSum {
  double volume, area;
  const gw_vface *face; /* its faces, in its slab's store (nullptr: not kept) */
  uint32_t nfaces;      /* faces stored */
  int32_t nface;        /* faces towards spheres at or above the threshold */
  int32_t surface;      /* 1 with a face on the top above the threshold */
};

/* Volumes (pyramids on the faces with apex at the centre), areas, face counts and surface
 * flags of the slab's spheres into cs, and their faces, in the slab's order, into faces
 * (nullptr: not kept). */
void store_slab(const Geometry &g, const FaceSums &fs, double thr, std::vector<CellSum> &cs,
                std::vector<gw_vface> *faces)
{
  size_t m = g.slab.k1 - g.slab.k0, nf = 0, c;
  for (size_t k = 0; faces && k < m; k++) {
    faces_of(fs, k, &c);
    nf += c;
  }
  if (faces) {
    faces->reserve(nf); // exact: the cells below point into it
  }
  for (size_t k = 0; k < m; k++) {
    const Slot *s = faces_of(fs, k, &c);
    CellSum &o = cs[g.slab.k0 + k];
    o = CellSum{fs.vol[k], 0.0, faces ? faces->data() + faces->size() : nullptr, (uint32_t)c, 0, 0};
    for (size_t a = 0; a < c; a++) {
      o.area += std::fabs(s[a].area);
    }
    for (size_t a = 0; a < c; a++) {
      gw_vface f = make_face(g, s[a].w, s[a].area);
      bool kept = f.area >= thr * o.area;
      o.nface += kept && f.nb >= 0;
      o.surface |= kept && f.nb == GW_VOR_TOP;
      if (faces) {
        faces->push_back(f);
      }
    }
  }
}

/* Allocate the result for n spheres (nf faces unless faces are not kept). */
gw_voronoi *result_alloc(size_t n, size_t nf, bool keep)
{
  gw_voronoi *v = (gw_voronoi *)calloc(1, sizeof *v);
  if (!v) {
    return nullptr;
  }
  v->n = n;
  v->pos = (double *)malloc(3 * n * sizeof(double));
  v->volume = (double *)malloc(n * sizeof(double));
  v->area = (double *)malloc(n * sizeof(double));
  v->phi = (double *)malloc(n * sizeof(double));
  v->surface = (int *)malloc(n * sizeof(int));
  v->nface = (int *)malloc(n * sizeof(int));
  v->face_start = (size_t *)malloc((n + 1) * sizeof(size_t));
  v->face = keep ? (gw_vface *)malloc((nf ? nf : 1) * sizeof(gw_vface)) : nullptr;
  if (!v->pos || !v->volume || !v->area || !v->phi || !v->surface || !v->nface || !v->face_start ||
      (keep && !v->face)) {
    gw_voronoi_free(v);
    return nullptr;
  }
  return v;
}

/* The result in frame order from the cells in spatial order: one pass that writes every
 * array in order and reads each cell once (the faces as one block), which is much
 * cheaper than scattering writes over all of them. */
gw_voronoi *gather(const Geometry &g, const std::vector<CellSum> &cs, bool keep)
{
  std::vector<uint32_t> rank(g.n);
  size_t nf = 0;
  for (size_t k = 0; k < g.n; k++) {
    rank[g.orig[k]] = (uint32_t)k;
    nf += cs[k].nfaces;
  }
  gw_voronoi *v = result_alloc(g.n, nf, keep);
  if (!v) {
    return nullptr;
  }
  v->face_start[0] = 0;
  for (size_t i = 0; i < g.n; i++) {
    size_t k = rank[i];
    const CellSum &c = cs[k];
    std::memcpy(v->pos + 3 * i, g.pos + 3 * k, 3 * sizeof(double));
    v->volume[i] = c.volume;
    v->area[i] = c.area;
    v->phi[i] = (kPi / 6.0) / c.volume;
    v->surface[i] = c.surface;
    v->nface[i] = c.nface;
    v->face_start[i + 1] = v->face_start[i] + c.nfaces;
    if (keep) {
      std::copy(c.face, c.face + c.nfaces, v->face + v->face_start[i]);
    }
  }
  return v;
}

/* Spread the bits of a 21-bit integer three apart (for a Morton key). */
uint64_t spread3(uint64_t x)
{
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

/* Sphere order slab by slab, and within a slab along a Morton curve of 2-diameter cells:
 * neighbours in space get nearby indices, so the per-sphere face sums stay in cache while
 * the cells are walked. */
std::vector<size_t> spatial_order(const std::vector<double> &pos, const std::vector<uint32_t> &slab)
{
  size_t n = pos.size() / 3;
  struct Key {
    uint32_t slab;
    uint64_t morton;
    size_t i;
    bool operator<(const Key &o) const
    {
      return slab != o.slab ? slab < o.slab : morton != o.morton ? morton < o.morton : i < o.i;
    }
  };
  std::vector<Key> key(n);
  for (size_t i = 0; i < n; i++) {
    uint64_t c[3];
    for (int a = 0; a < 3; a++) {
      c[a] = (uint64_t)std::fmin(2097151.0, std::fmax(0.0, pos[3 * i + a] / 2.0));
    }
    key[i] = Key{slab[i], spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2, i};
  }
  std::sort(key.begin(), key.end());
  std::vector<size_t> order(n);
  for (size_t k = 0; k < n; k++) {
    order[k] = key[k].i;
  }
  return order;
}

const size_t kAutoSlab = 25000;   /* automatic slabs: one per this many spheres ... */
const size_t kThreadSlab = 10000; /* with threads, slabs down to this many spheres */
const size_t kAutoSlabsZ = 4;     /* ... up to this many height slabs (bench/bench_order) */
const double kSlabWidth = 8.0;    /* ... or side slabs at least this many halos wide */

/* Threads asked for: par->threads, or all online CPUs for 0. */
int thread_count(const gw_voronoi_params *par)
{
  int t = par->threads > 0 ? par->threads : gw_core_count();
  return std::max(1, t);
}

/* The axis the slabs cut: par->slab_axis, or the longest extent of the bed (a wide bed is
 * cut into columns, whose margins are only as large as its height times its depth). */
int slab_axis(const gw_voronoi_params *par, double lx, double ly, double ztop)
{
  if (par->slab_axis >= 0) {
    return par->slab_axis;
  }
  return ztop > std::fmax(lx, ly) ? 2 : (ly > lx ? 1 : 0);
}

/* How many slabs: enough to keep each within par->slab_spheres, or automatically few
 * enough that the margins cost little and many enough that one slab's triangulation is
 * a fraction of the results' memory, one per thread where slabs still pay their margins,
 * and a multiple of the threads.  extent: the bed's length along the cut axis. */
size_t slab_count(const gw_voronoi_params *par, size_t n, int axis, double extent)
{
  if (par->slab_spheres > 0) {
    return (n + (size_t)par->slab_spheres - 1) / (size_t)par->slab_spheres;
  }
  size_t t = (size_t)thread_count(par);
  size_t most = axis == 2 ? kAutoSlabsZ : (size_t)(extent / (kSlabWidth * par->halo));
  size_t ns = std::min(most, std::max(n / kAutoSlab, std::min(t, n / kThreadSlab)));
  // a multiple of the threads, so that none idles through the last slab alone
  return std::max((size_t)1, ns > t ? ns / t * t : ns);
}

/* Lower boundaries of the slabs past the first, at quantiles of the centres' coordinates
 * along the axis so that each owns about as many; none for one slab. */
std::vector<double> slab_bounds(size_t ns, int axis, const std::vector<double> &pos)
{
  size_t n = pos.size() / 3;
  std::vector<double> bounds;
  if (ns <= 1) {
    return bounds;
  }
  std::vector<double> z(n);
  double zmin = INFINITY;
  for (size_t i = 0; i < n; i++) {
    z[i] = pos[3 * i + (size_t)axis];
    zmin = std::fmin(zmin, z[i]);
  }
  size_t lo = 0;
  for (size_t s = 1; s < ns; s++) {
    // each quantile from the part above the last: a few linear passes, not a sort
    size_t k = s * n / ns;
    std::nth_element(z.begin() + (long)lo, z.begin() + (long)k, z.end());
    lo = k;
    // a boundary at a centre's coordinate, strictly rising: no slab is empty
    if (z[k] > zmin && (bounds.empty() || z[k] > bounds.back())) {
      bounds.push_back(z[k]);
    }
  }
  return bounds;
}

/* The slabs of the spatial order: owned ranges, extents and layer planes. */
std::vector<Slab> make_slabs(const std::vector<double> &bounds, const std::vector<double> &spos,
                             int axis, double lx, double ly, double ztop)
{
  size_t n = spos.size() / 3;
  std::vector<Slab> slabs(bounds.size() + 1);
  double top[3] = {lx, ly, ztop};
  for (size_t s = 0; s < slabs.size(); s++) {
    Slab &t = slabs[s];
    t = Slab{0, 0, INFINITY, -INFINITY, {0.0, 0.0, 0.0}, {lx, ly, ztop}};
    t.lo[axis] = s ? bounds[s - 1] : 0.0;
    t.hi[axis] = s < bounds.size() ? bounds[s] : top[axis];
  }
  size_t s = 0;
  for (size_t k = 0; k < n; k++) {
    double z = spos[3 * k + (size_t)axis];
    while (s < bounds.size() && z >= bounds[s]) {
      slabs[++s].k0 = k;
    }
    slabs[s].k1 = k + 1;
    slabs[s].cmin = std::fmin(slabs[s].cmin, z);
    slabs[s].cmax = std::fmax(slabs[s].cmax, z);
  }
  return slabs;
}

/* Check the parameters and the frame; wrap the centres into the box. */
gw_status check_input(const gw_voronoi_params *par, const gw_frame *f, std::vector<double> &pos,
                      double *zmax)
{
  if (!(par->halo > 0.0) || !std::isfinite(par->halo) || !(par->top_margin > 0.0) ||
      !std::isfinite(par->top_margin) || !(par->face_threshold >= 0.0)) {
    return gw_error(GW_ERR_ARG, "voronoi: halo and top margin must be positive and finite, "
                                "the face threshold >= 0");
  }
  if (par->threads < 0) {
    return gw_error(GW_ERR_ARG, "voronoi: threads must be >= 0, got %d", par->threads);
  }
  if (par->slab_axis < -1 || par->slab_axis > 2) {
    return gw_error(GW_ERR_ARG, "voronoi: slab_axis must be -1, 0, 1 or 2, got %d", par->slab_axis);
  }
  if (par->slab_spheres < 0) {
    return gw_error(GW_ERR_ARG, "voronoi: slab_spheres must be >= 0, got %ld", par->slab_spheres);
  }
  if (f->n < 1 || f->n > 0x7fffffffu) {
    return gw_error(GW_ERR_ARG, "voronoi: need between 1 and 2^31 - 1 spheres, got %zu", f->n);
  }
  if (!(f->box.lx > 0.0 && f->box.ly > 0.0) || !std::isfinite(f->box.lx) ||
      !std::isfinite(f->box.ly)) {
    return gw_error(GW_ERR_ARG, "voronoi: the box must have positive finite lx, ly");
  }
  pos.assign(f->pos, f->pos + 3 * f->n);
  *zmax = 0.0;
  for (size_t i = 0; i < f->n; i++) {
    double *p = &pos[3 * i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      return gw_error(GW_ERR_ARG, "voronoi: sphere %zu has a non-finite centre", i);
    }
    if (!(p[2] > 0.0)) {
      return gw_error(GW_ERR_ARG, "voronoi: sphere %zu is not above the base (z = %g)", i, p[2]);
    }
    gw_box_wrap(&f->box, p);
    *zmax = std::fmax(*zmax, p[2]);
  }
  return GW_OK;
}

/* The next width of one side of the halo, given what the cells need there. */
double widen(double h, double need, double hmax)
{
  if (need <= h) {
    return h;
  }
  // at most double: while the halo is too narrow, tetrahedra at its edge reach far images
  // and overstate the need
  return std::fmin(hmax, std::fmin(2.0 * h, 1.25 * need + 0.01));
}

/* Triangulate the slab until every owned cell is exact: a tetrahedron is in the
 * triangulation of the infinite image set when no image lies inside its circumsphere.
 * Every image in the halo's layer is inserted, and those of the wider pool layer are
 * looked up: while some circumsphere at an owned vertex holds pool points, they are
 * inserted (a few loose cells at the base and the top reach far; the bulk does not).  A
 * circumsphere that leaves the pool layer widens the halo, inserting the missing shell. */
gw_status build(Geometry &g, DT &dt, std::vector<DT::Vertex_handle> &vh, int *widenings,
                Halo *need_out)
{
  // images are coded with shifts of at most 127 boxes; far beyond any sane need
  double hmax = 100.0 * std::fmin(g.lx, g.ly);
  Halo hold, need;
  std::vector<std::pair<Point, double>> out;
  Points extra;
  for (*widenings = 0;; (*widenings)++) {
    Pool pool;
    insert_shell(g, *widenings ? &hold : nullptr, dt, &pool.pts);
    pool.build();
    gw_status st = *widenings ? GW_OK : real_vertices(g, dt, vh);
    if (st != GW_OK) {
      return st;
    }
    Halo wide = pool_of(g.halo);
    for (;;) {
      need = circumcentres(g, dt, out);
      if (need.side > wide.side || need.base > wide.base || need.top > wide.top) {
        break;
      }
      extra.clear();
      for (const auto &b : out) {
        pool.take(b.first, b.second, extra);
      }
      if (extra.empty()) {
        *need_out = need;
        return GW_OK;
      }
      dt.insert(extra.begin(), extra.end());
    }
    double widest = std::fmax(g.halo.side, std::fmax(g.halo.base, g.halo.top));
    if (widest >= hmax || *widenings >= 16) {
      return gw_error(GW_ERR_NUMERIC, "voronoi: cells still reach beyond a halo of %g", widest);
    }
    hold = g.halo;
    g.halo.side = widen(g.halo.side, need.side, hmax);
    g.halo.base = widen(g.halo.base, need.base, hmax);
    g.halo.top = widen(g.halo.top, need.top, hmax);
  }
}

/* The starting halo of every slab: h on all sides.  The pool, not a wide halo, catches
 * the few loose cells that reach far; and the halo must not depend on which slab a
 * thread ran before, since it decides which points are inserted, hence the
 * triangulation's cell order and the last bits of the sums. */
Halo start_halo(double h)
{
  return Halo{h, h, h};
}

/* The face sums of the slab's own cells; its triangulation is freed on return. */
gw_status slab_faces(Geometry &g, FaceSums &fs, int *widenings, Halo *need)
{
  DT dt;
  // the infinite vertex is never a sphere: without a code of its own, touches_owned would
  // read uninitialised memory on the hull's cells (and widen the halo when it looked owned)
  dt.infinite_vertex()->info() = UINT64_MAX;
  std::vector<DT::Vertex_handle> vh;
  gw_status st = build(g, dt, vh, widenings, need);
  return st == GW_OK ? collect_faces(g, dt, vh.size(), fs) : st;
}

/* Give the freed triangulations back to the system: glibc keeps the many small blocks of
 * a freed triangulation resident, and the caller's next stage would stack on top. */
void release_free_memory()
{
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

/* What one slab's triangulation used: its final halo and how often it was widened. */
struct SlabRun {
  Halo halo;
  int widenings;
};

/* Triangulate slab s starting from the halo start, and store its cells in cs and faces
 * (disjoint per slab, so slabs may run at once).  *need gets what its cells needed. */
gw_status run_one(const gw_voronoi_params *par, Geometry g, size_t s, const Halo &start,
                  std::vector<CellSum> &cs, std::vector<std::vector<gw_vface>> &faces, SlabRun *run,
                  Halo *need)
{
  g.slab = (*g.slabs)[s];
  g.own0 = encode((long)g.slab.k0, 0, 0, 0);
  g.own1 = encode((long)g.slab.k1, 0, 0, 0);
  g.halo = start;
  FaceSums fs;
  run->widenings = 0;
  gw_status st = slab_faces(g, fs, &run->widenings, need);
  if (st == GW_OK) {
    store_slab(g, fs, par->face_threshold, cs, par->keep_faces ? &faces[s] : nullptr);
    run->halo = g.halo;
  }
  return st;
}

/* The slabs of a threaded run, handed out by core's pool; errors and exceptions stay
 * with their slab, as a status and text (gw_error's message is per thread), so the
 * caller can report the first one in slab order. */
struct SlabJob {
  const gw_voronoi_params *par;
  const Geometry *g;
  std::vector<CellSum> *cs;
  std::vector<std::vector<gw_vface>> *faces;
  std::vector<SlabRun> *runs;
  std::vector<gw_status> st; /* per slab */
  std::vector<std::string> why;
  std::vector<Halo> need; /* per worker: what its slabs so far needed */
};

void slab_item(void *ctx, size_t s, int worker)
{
  SlabJob *j = static_cast<SlabJob *>(ctx);
  try {
    Halo start = start_halo(j->par->halo);
    j->st[s] = run_one(j->par, *j->g, s, start, *j->cs, *j->faces, &(*j->runs)[s],
                       &j->need[(size_t)worker]);
    if (j->st[s] != GW_OK) {
      j->why[s] = gw_error_message();
    }
  } catch (const std::bad_alloc &) {
    j->st[s] = GW_ERR_NOMEM;
    j->why[s] = "voronoi: out of memory triangulating a slab";
  } catch (const std::exception &e) {
    j->st[s] = GW_ERR_NUMERIC;
    j->why[s] = std::string("voronoi: CGAL failed: ") + e.what();
  }
}

/* Every slab: in order on this thread, or on par->threads threads at once. */
gw_status run_slabs(const gw_voronoi_params *par, const Geometry &g, const std::vector<Slab> &slabs,
                    std::vector<CellSum> &cs, std::vector<std::vector<gw_vface>> &faces,
                    std::vector<SlabRun> &runs)
{
  size_t nt = std::min((size_t)thread_count(par), slabs.size());
  if (nt <= 1) {
    Halo need = {0.0, 0.0, 0.0};
    for (size_t s = 0; s < slabs.size(); s++) {
      Halo start = start_halo(par->halo);
      gw_status st = run_one(par, g, s, start, cs, faces, &runs[s], &need);
      if (st != GW_OK) {
        return st;
      }
    }
    return GW_OK;
  }
  SlabJob j{par,
            &g,
            &cs,
            &faces,
            &runs,
            std::vector<gw_status>(slabs.size(), GW_OK),
            std::vector<std::string>(slabs.size()),
            std::vector<Halo>(nt, Halo{0.0, 0.0, 0.0})};
  gw_pool_run((int)nt, slabs.size(), slab_item, &j);
  for (size_t s = 0; s < slabs.size(); s++) {
    if (j.st[s] != GW_OK) {
      return gw_error(j.st[s], "%s", j.why[s].c_str());
    }
  }
  return GW_OK;
}

gw_status compute(const gw_voronoi_params *par, const gw_frame *f, gw_voronoi **out)
{
  std::vector<double> pos;
  double zmax = 0.0;
  gw_status st = check_input(par, f, pos, &zmax);
  if (st != GW_OK) {
    return st;
  }
  double ztop = zmax + par->top_margin;
  int axis = slab_axis(par, f->box.lx, f->box.ly, ztop);
  double extent[3] = {f->box.lx, f->box.ly, ztop};
  std::vector<double> bounds = slab_bounds(slab_count(par, f->n, axis, extent[axis]), axis, pos);
  std::vector<uint32_t> slab_of(f->n);
  for (size_t i = 0; i < f->n; i++) {
    slab_of[i] =
        (uint32_t)(std::upper_bound(bounds.begin(), bounds.end(), pos[3 * i + (size_t)axis]) -
                   bounds.begin());
  }
  std::vector<size_t> orig = spatial_order(pos, slab_of);
  std::vector<uint32_t>().swap(slab_of);
  std::vector<double> spos(pos.size());
  for (size_t k = 0; k < f->n; k++) {
    std::memcpy(&spos[3 * k], &pos[3 * orig[k]], 3 * sizeof(double));
  }
  std::vector<double>().swap(pos);
  std::vector<Slab> slabs = make_slabs(bounds, spos, axis, f->box.lx, f->box.ly, ztop);
  Geometry g = {f->n,        f->box.lx,   f->box.ly, ztop,     axis, {0.0, 0.0, 0.0},
                spos.data(), orig.data(), &slabs,    slabs[0], 0,    0};
  std::vector<CellSum> cs(f->n);
  std::vector<std::vector<gw_vface>> faces(slabs.size());
  std::vector<SlabRun> runs(slabs.size());
  if ((st = run_slabs(par, g, slabs, cs, faces, runs)) != GW_OK) {
    return st;
  }
  // the base and top widths of the slabs that reach the base and the top
  Halo used = {0.0, 0.0, 0.0};
  int widest = 0;
  for (size_t s = 0; s < runs.size(); s++) {
    const SlabRun &r = runs[s];
    used.side = std::fmax(used.side, r.halo.side);
    used.base = axis < 2 || s == 0 ? std::fmax(used.base, r.halo.base) : used.base;
    used.top = axis < 2 || s + 1 == runs.size() ? std::fmax(used.top, r.halo.top) : used.top;
    widest = std::max(widest, r.widenings);
  }
  gw_voronoi *v = gather(g, cs, par->keep_faces != 0);
  if (!v) {
    return gw_error(GW_ERR_NOMEM, "voronoi: out of memory for %zu cells", f->n);
  }
  v->lx = g.lx;
  v->ly = g.ly;
  v->ztop = ztop;
  v->halo[0] = used.side;
  v->halo[1] = used.base;
  v->halo[2] = used.top;
  v->widenings = widest;
  v->face_threshold = par->face_threshold;
  *out = v;
  return GW_OK;
}

} // namespace

extern "C" {

gw_voronoi_params gw_voronoi_params_default(void)
{
  gw_voronoi_params p;
  p.halo = 2.0;
  p.top_margin = 0.5;
  p.face_threshold = 1e-8;
  p.keep_faces = 1;
  p.slab_spheres = 0;
  p.threads = 0;
  p.slab_axis = -1;
  return p;
}

gw_status gw_voronoi_compute(const gw_voronoi_params *par, const gw_frame *f, gw_voronoi **out)
{
  *out = nullptr;
  // CGAL reports failed preconditions and allocation failures as exceptions: none may
  // cross into C
  try {
    gw_status st = compute(par, f, out);
    release_free_memory();
    return st;
  } catch (const std::bad_alloc &) {
    return gw_error(GW_ERR_NOMEM, "voronoi: out of memory triangulating %zu spheres", f->n);
  } catch (const std::exception &e) {
    return gw_error(GW_ERR_NUMERIC, "voronoi: CGAL failed: %s", e.what());
  }
}

void gw_voronoi_free(gw_voronoi *v)
{
  if (!v) {
    return;
  }
  free(v->pos);
  free(v->volume);
  free(v->area);
  free(v->phi);
  free(v->surface);
  free(v->nface);
  free(v->face_start);
  free(v->face);
  free(v);
}

void gw_voronoi_normal(const gw_voronoi *v, size_t i, const gw_vface *fc, double n[3])
{
  if (fc->nb < 0) {
    n[0] = n[1] = 0.0;
    n[2] = fc->nb == GW_VOR_BASE ? -1.0 : 1.0;
    return;
  }
  const double *a = v->pos + 3 * i, *b = v->pos + 3 * (size_t)fc->nb;
  double d[3] = {b[0] + fc->sx * v->lx - a[0], b[1] + fc->sy * v->ly - a[1], b[2] - a[2]};
  double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (int k = 0; k < 3; k++) {
    n[k] = d[k] / len;
  }
}

int gw_voronoi_kept(const gw_voronoi *v, size_t i, const gw_vface *fc)
{
  return fc->area >= v->face_threshold * v->area[i];
}

} // extern "C"
