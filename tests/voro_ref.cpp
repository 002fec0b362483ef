/* tests/voro_ref.cpp -- reference cell volumes from voro++'s library (Debian voro++-dev), an
 * independent cell-by-cell plane-cutting implementation, for test_voronoi.  The container is
 * periodic in x and y and walled at z = 0 and z = ztop, the geometry of order/gw_order.h. */
#include <cmath>
#include <cstddef>

#include <voro++.hh>

extern "C" int gw_test_voro_volumes(size_t n, const double *pos, double lx, double ly, double ztop,
                                    double *vol);

extern "C" int gw_test_voro_volumes(size_t n, const double *pos, double lx, double ly, double ztop,
                                    double *vol)
{
  // about five particles per block, as voro++'s documentation advises
  double per = std::cbrt(5.0 * lx * ly * ztop / (double)n);
  int nx = (int)std::fmax(1.0, lx / per), ny = (int)std::fmax(1.0, ly / per);
  int nz = (int)std::fmax(1.0, ztop / per);
  voro::container con(0, lx, 0, ly, 0, ztop, nx, ny, nz, true, true, false, 8);
  for (size_t i = 0; i < n; i++) {
    con.put((int)i, pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    vol[i] = -1.0;
  }
  voro::c_loop_all loop(con);
  voro::voronoicell cell;
  int done = 0;
  if (loop.start()) {
    do {
      if (con.compute_cell(cell, loop)) {
        vol[loop.pid()] = cell.volume();
        done++;
      }
    } while (loop.inc());
  }
  return done;
}
