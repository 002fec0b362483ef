/* analyze/voronoi_cgal.cpp -- Voronoi cells of an x-y periodic bed with a base and a cut
 * top, as the dual of CGAL's Delaunay_triangulation_3.  The only C++ file of granwave.
 *
 * Geometry (reference/analysis.md §5).  CGAL has no x-y-only periodic triangulation, so the
 * real centres are triangulated together with image points that carry their original ids:
 * x-y periodic images, mirror images across the base z = 0 and across the top plane
 * z = ztop.  The bisector of a centre and its own mirror is exactly the plane, so the base
 * and top become cell faces with no clipping code, and for points inside the slab the
 * mirrors never beat the originals, so the cells inside the slab are the true ones.
 *
 * Images are only inserted within a layer around the box, its width kept separately for
 * the sides, below the base and above the top (where a loose surface needs the most).  A
 * Delaunay tetrahedron is certainly part of the triangulation of the infinite image set
 * when its circumsphere lies inside that layer, since every image point there is present.  So after
 * triangulating, the circumspheres of all tetrahedra touching a real vertex are checked;
 * if one sticks out, the images of a wider shell are inserted (the triangulation is
 * incremental) and the check repeated.  Dense beds need one pass; a handful of spheres in
 * a wide box needs a few.
 *
 * Faces are summed tetrahedron by tetrahedron: each contributes one fan triangle to the
 * polygon of each of its six edges, the polygon's order coming exactly from the cells'
 * positive orientation.  That walks the cells in memory order, which is several times
 * faster than circulating around every Delaunay edge.
 *
 * Kernel: exact predicates, inexact constructions (Epick).  Cospherical points (fcc's
 * octahedral holes) are split by CGAL's symbolic perturbation into tetrahedra whose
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
#include <iterator>
#include <new>
#include <utility>
#include <vector>

#include "voronoi.h"

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef CGAL::Triangulation_vertex_base_with_info_3<uint64_t, K> Vb;
typedef CGAL::Delaunay_triangulation_cell_base_3<K> Dcb;
typedef CGAL::Triangulation_cell_base_with_info_3<long, K, Dcb> Cb;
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

bool is_real(uint64_t c) { return (c >> 32) == encode(0, 0, 0, 0) >> 32; }

/* Widths of the image layer: around the sides, below the base, above the top plane. */
struct Halo {
  double side, base, top;
};

/* The box, the centres wrapped into it, and the current halo. */
struct Geometry {
  size_t n;
  double lx, ly, ztop;
  Halo halo;
  const double *pos;   /* n x 3, wrapped, in spatial order */
  const size_t *orig;  /* n, the frame's index of each sphere in that order */
};

/* True when (x, y, z) lies in the cut box widened by h on every side. */
bool in_halo(const Geometry &g, const Halo &h, double x, double y, double z)
{
  return x >= -h.side && x <= g.lx + h.side && y >= -h.side && y <= g.ly + h.side &&
         z >= -h.base && z <= g.ztop + h.top;
}

/* Append every image of centre i in the widened box of g.halo but not in that of hold
 * (nullptr: none). */
void add_images(const Geometry &g, const Halo *hold, long i,
                std::vector<std::pair<Point, uint64_t>> &pts)
{
  const double *p = g.pos + 3 * i;
  const Halo &h = g.halo;
  int kx = (int)std::ceil(h.side / g.lx), ky = (int)std::ceil(h.side / g.ly);
  double zs[3] = {p[2], -p[2], 2.0 * g.ztop - p[2]};
  for (int mz = 0; mz < 3; mz++) {
    for (int sy = -ky; sy <= ky; sy++) {
      double y = p[1] + sy * g.ly;
      for (int sx = -kx; sx <= kx; sx++) {
        double x = p[0] + sx * g.lx;
        if ((sx || sy || mz) && in_halo(g, h, x, y, zs[mz]) &&
            !(hold && in_halo(g, *hold, x, y, zs[mz]))) {
          pts.push_back(std::make_pair(Point(x, y, zs[mz]), encode(i, sx, sy, mz)));
        }
      }
    }
  }
}

/* The real vertex of every sphere; a sphere without one coincides with another. */
gw_status real_vertices(const Geometry &g, DT &dt, std::vector<DT::Vertex_handle> &vh)
{
  vh.assign(g.n, DT::Vertex_handle());
  for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
    if (is_real(v->info())) {
      vh[(size_t)decode(v->info()).id] = v;
    }
  }
  for (size_t i = 0; i < g.n; i++) {
    if (vh[i] == DT::Vertex_handle()) {
      const double *p = g.pos + 3 * i;
      long j = decode(dt.nearest_vertex(Point(p[0], p[1], p[2]))->info()).id;
      return gw_error(GW_ERR_ARG, "spheres %zu and %zu have the same centre (%g, %g, %g)",
                      g.orig[i], g.orig[(size_t)j], p[0], p[1], p[2]);
    }
  }
  return GW_OK;
}

/* True when some vertex of cell c is a real centre. */
bool touches_real(const DT::Cell_handle &c)
{
  for (int k = 0; k < 4; k++) {
    if (is_real(c->vertex(k)->info())) {
      return true;
    }
  }
  return false;
}

/* Circumcentres of the cells around real vertices (indexed by cell info) and the halo
 * they need: how far their circumspheres reach out of the cut box on each side; infinity
 * if a real vertex is on the hull. */
Halo circumcentres(const Geometry &g, DT &dt, std::vector<Point> &cc)
{
  Halo need = {0.0, 0.0, 0.0};
  cc.clear();
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c) {
    c->info() = -1;
    if (dt.is_infinite(c)) {
      if (touches_real(c)) {
        need.side = need.base = need.top = INFINITY;
      }
      continue;
    }
    if (!touches_real(c)) {
      continue;
    }
    Point o = dt.dual(c);
    double r = std::sqrt(CGAL::squared_distance(o, c->vertex(0)->point()));
    double side[4] = {-(o.x() - r), o.x() + r - g.lx, -(o.y() - r), o.y() + r - g.ly};
    for (double d : side) {
      need.side = std::fmax(need.side, d);
    }
    need.base = std::fmax(need.base, r - o.z());
    need.top = std::fmax(need.top, o.z() + r - g.ztop);
    c->info() = (long)cc.size();
    cc.push_back(o);
  }
  return need;
}

/* One face of a real cell while it is summed: the neighbouring vertex's image code (unique
 * per vertex) and the area so far. */
struct Slot {
  uint64_t w;
  double area;
};

const int kSlots = 24; /* faces held per cell before it falls back to edge circulation */

/* Per-sphere face accumulators; a cell with more faces than kSlots overflows. */
struct FaceSums {
  std::vector<Slot> slot;     /* n x kSlots */
  std::vector<int> count;     /* n, slots used; -1 once overflowed */
  std::vector<double> vol;    /* n, cell volumes: pyramids on the faces, apex at the centre */
  void add(long i, uint64_t w, double a, double h)
  {
    int &c = count[(size_t)i];
    vol[(size_t)i] += a * h / 3.0;
    if (c < 0) {
      return;
    }
    Slot *s = &slot[(size_t)i * kSlots];
    for (int k = 0; k < c; k++) {
      if (s[k].w == w) {
        s[k].area += a;
        return;
      }
    }
    if (c == kSlots) {
      c = -1;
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
void cell_face_parts(const DT::Cell_handle &c, const std::vector<Point> &cc, FaceSums &fs)
{
  static const int edges[6][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 3, 1, 2},
                                  {1, 2, 0, 3}, {1, 3, 0, 2}, {2, 3, 0, 1}};
  const Point &o = cc[(size_t)c->info()];
  for (const int *e : edges) {
    // every cell around an edge must turn the same way and fan from the same end: take
    // the edge from the vertex at the lower address
    int ia = e[0], ib = e[1];
    if (std::less<const void *>()(&*c->vertex(ib), &*c->vertex(ia))) {
      std::swap(ia, ib);
    }
    DT::Vertex_handle a = c->vertex(ia), b = c->vertex(ib);
    bool ra = is_real(a->info()), rb = is_real(b->info());
    if (!ra && !rb) {
      continue;
    }
    const Point &q = cc[(size_t)c->neighbor(next_facet(ia, ib, e[2], e[3]))->info()];
    K::Vector_3 n = b->point() - a->point();
    double len = std::sqrt(n.squared_length());
    double part = 0.5 * (CGAL::cross_product(o - a->point(), q - a->point()) * n) / len;
    if (ra) {
      fs.add(decode(a->info()).id, b->info(), part, 0.5 * len);
    }
    if (rb) {
      fs.add(decode(b->info()).id, a->info(), part, 0.5 * len);
    }
  }
}

/* Area of the Voronoi face dual to edge e by circulating its cells (overflowed cells). */
double face_area(const DT &dt, const DT::Edge &e, const std::vector<Point> &cc)
{
  DT::Cell_circulator c = dt.incident_cells(e), done = c;
  const Point *p0 = nullptr, *prev = nullptr;
  K::Vector_3 sum(0, 0, 0);
  do {
    const Point *p = &cc[(size_t)c->info()];
    if (!p0) {
      p0 = p;
    } else if (prev) {
      sum = sum + CGAL::cross_product(*prev - *p0, *p - *p0);
    }
    prev = p;
  } while (++c != done);
  return 0.5 * std::sqrt(sum.squared_length());
}

/* Sum the faces cell by cell over the tetrahedra, which walks memory in order; a sphere
 * with more than kSlots faces is redone by edge circulation into over[k]. */
void collect_faces(const DT &dt, const std::vector<DT::Vertex_handle> &vh,
                   const std::vector<Point> &cc, FaceSums &fs,
                   std::vector<std::vector<Slot>> &over)
{
  fs.slot.resize(vh.size() * kSlots);
  fs.count.assign(vh.size(), 0);
  fs.vol.assign(vh.size(), 0.0);
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    if (c->info() >= 0) {
      cell_face_parts(c, cc, fs);
    }
  }
  over.resize(vh.size());
  for (size_t k = 0; k < vh.size(); k++) {
    if (fs.count[k] >= 0) {
      continue;
    }
    std::vector<DT::Edge> edges;
    dt.finite_incident_edges(vh[k], std::back_inserter(edges));
    fs.vol[k] = 0.0;
    for (const DT::Edge &e : edges) {
      DT::Vertex_handle a = e.first->vertex(e.second), b = e.first->vertex(e.third);
      DT::Vertex_handle w = a == vh[k] ? b : a;
      double area = face_area(dt, e, cc);
      over[k].push_back(Slot{w->info(), area});
      fs.vol[k] += area * std::sqrt(CGAL::squared_distance(vh[k]->point(), w->point())) / 6.0;
    }
  }
}

/* The faces of internal sphere k. */
const Slot *faces_of(const FaceSums &fs, const std::vector<std::vector<Slot>> &over, size_t k,
                     size_t *m)
{
  if (fs.count[k] >= 0) {
    *m = (size_t)fs.count[k];
    return &fs.slot[k * kSlots];
  }
  *m = over[k].size();
  return over[k].data();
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

/* Allocate the result arrays for n spheres and nf faces. */
gw_voronoi *result_alloc(size_t n, size_t nf, int keep_faces)
{
  gw_voronoi *v = (gw_voronoi *)calloc(1, sizeof *v);
  if (!v) {
    return nullptr;
  }
  v->n = n;
  v->pos = (double *)malloc(3 * n * sizeof(double));
  v->volume = (double *)calloc(n, sizeof(double));
  v->area = (double *)calloc(n, sizeof(double));
  v->phi = (double *)calloc(n, sizeof(double));
  v->surface = (int *)calloc(n, sizeof(int));
  v->nface = (int *)calloc(n, sizeof(int));
  v->face_start = (size_t *)calloc(n + 1, sizeof(size_t));
  v->face = keep_faces ? (gw_vface *)malloc((nf ? nf : 1) * sizeof(gw_vface)) : nullptr;
  if (!v->pos || !v->volume || !v->area || !v->phi || !v->surface || !v->nface ||
      !v->face_start || (keep_faces && !v->face)) {
    gw_voronoi_free(v);
    return nullptr;
  }
  return v;
}

/* Volumes (pyramids on the faces with apex at the centre), areas, face counts and surface
 * flags, and the faces grouped by sphere in frame order. */
void fill_result(const Geometry &g, const FaceSums &fs, const std::vector<std::vector<Slot>> &over,
                 double thr, gw_voronoi *v)
{
  for (size_t k = 0; k < g.n; k++) {
    size_t m, i = g.orig[k];
    const Slot *s = faces_of(fs, over, k, &m);
    v->face_start[i + 1] = m;
    v->volume[i] = fs.vol[k];
    for (size_t a = 0; a < m; a++) {
      v->area[i] += std::fabs(s[a].area);
    }
    v->phi[i] = (kPi / 6.0) / v->volume[i];
    std::memcpy(v->pos + 3 * i, g.pos + 3 * k, 3 * sizeof(double));
  }
  for (size_t i = 0; i < g.n; i++) {
    v->face_start[i + 1] += v->face_start[i];
  }
  for (size_t k = 0; k < g.n; k++) {
    size_t m, i = g.orig[k];
    const Slot *s = faces_of(fs, over, k, &m);
    for (size_t a = 0; a < m; a++) {
      gw_vface f = make_face(g, s[a].w, s[a].area);
      bool kept = f.area >= thr * v->area[i];
      v->nface[i] += kept && f.nb >= 0;
      v->surface[i] |= kept && f.nb == GW_VOR_TOP;
      if (v->face) {
        v->face[v->face_start[i] + a] = f;
      }
    }
  }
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

/* Sphere order along a Morton curve of 2-diameter cells: neighbours in space get nearby
 * indices, so the per-sphere face sums stay in cache while the cells are walked. */
std::vector<size_t> spatial_order(const std::vector<double> &pos)
{
  size_t n = pos.size() / 3;
  std::vector<std::pair<uint64_t, size_t>> key(n);
  for (size_t i = 0; i < n; i++) {
    uint64_t c[3];
    for (int a = 0; a < 3; a++) {
      c[a] = (uint64_t)std::fmin(2097151.0, std::fmax(0.0, pos[3 * i + a] / 2.0));
    }
    key[i] = std::make_pair(spread3(c[0]) | spread3(c[1]) << 1 | spread3(c[2]) << 2, i);
  }
  std::sort(key.begin(), key.end());
  std::vector<size_t> order(n);
  for (size_t k = 0; k < n; k++) {
    order[k] = key[k].second;
  }
  return order;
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

/* Insert the images between halo hold and g.halo (hold nullptr: the centres too). */
void insert_shell(const Geometry &g, const Halo *hold, DT &dt)
{
  std::vector<std::pair<Point, uint64_t>> pts;
  pts.reserve(!hold ? g.n + g.n / 4 : g.n / 8);
  for (size_t i = 0; i < g.n; i++) {
    const double *p = g.pos + 3 * i;
    if (!hold) {
      pts.push_back(std::make_pair(Point(p[0], p[1], p[2]), encode((long)i, 0, 0, 0)));
    }
    add_images(g, hold, (long)i, pts);
  }
  dt.insert(pts.begin(), pts.end());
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

/* Triangulate, widening the halo until every real cell is exact: a tetrahedron whose
 * circumsphere lies inside the widened box is in the triangulation of the infinite image
 * set, so the missing images of a wider shell are inserted until that holds. */
gw_status build(Geometry &g, DT &dt, std::vector<DT::Vertex_handle> &vh, std::vector<Point> &cc,
                int *widenings)
{
  // images are coded with shifts of at most 127 boxes; far beyond any sane need
  double hmax = 100.0 * std::fmin(g.lx, g.ly);
  Halo hold;
  for (*widenings = 0;; (*widenings)++) {
    insert_shell(g, *widenings ? &hold : nullptr, dt);
    gw_status st = *widenings ? GW_OK : real_vertices(g, dt, vh);
    if (st != GW_OK) {
      return st;
    }
    Halo need = circumcentres(g, dt, cc);
    if (need.side <= g.halo.side && need.base <= g.halo.base && need.top <= g.halo.top) {
      return GW_OK;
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

gw_status compute(const gw_voronoi_params *par, const gw_frame *f, gw_voronoi **out)
{
  std::vector<double> pos;
  double zmax = 0.0;
  gw_status st = check_input(par, f, pos, &zmax);
  if (st != GW_OK) {
    return st;
  }
  std::vector<size_t> orig = spatial_order(pos);
  std::vector<double> spos(pos.size());
  for (size_t k = 0; k < f->n; k++) {
    std::memcpy(&spos[3 * k], &pos[3 * orig[k]], 3 * sizeof(double));
  }
  std::vector<double>().swap(pos);
  Geometry g = {f->n, f->box.lx, f->box.ly, zmax + par->top_margin,
                {par->halo, par->halo, par->halo}, spos.data(), orig.data()};
  DT dt;
  std::vector<Point> cc;
  std::vector<DT::Vertex_handle> vh;
  int widenings = 0;
  if ((st = build(g, dt, vh, cc, &widenings)) != GW_OK) {
    return st;
  }
  FaceSums fs;
  std::vector<std::vector<Slot>> over;
  collect_faces(dt, vh, cc, fs, over);
  std::vector<Point>().swap(cc);
  size_t nf = 0;
  for (size_t k = 0; k < g.n; k++) {
    size_t m;
    faces_of(fs, over, k, &m);
    nf += m;
  }
  gw_voronoi *v = result_alloc(g.n, nf, par->keep_faces);
  if (!v) {
    return gw_error(GW_ERR_NOMEM, "voronoi: out of memory for %zu cells", g.n);
  }
  v->lx = g.lx;
  v->ly = g.ly;
  v->ztop = g.ztop;
  v->halo[0] = g.halo.side;
  v->halo[1] = g.halo.base;
  v->halo[2] = g.halo.top;
  v->widenings = widenings;
  v->face_threshold = par->face_threshold;
  fill_result(g, fs, over, par->face_threshold, v);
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
  return p;
}

gw_status gw_voronoi_compute(const gw_voronoi_params *par, const gw_frame *f, gw_voronoi **out)
{
  *out = nullptr;
  // CGAL reports failed preconditions and allocation failures as exceptions: none may
  // cross into C
  try {
    return compute(par, f, out);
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
