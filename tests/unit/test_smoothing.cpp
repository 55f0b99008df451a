// Unit tests of the Voronoi smoothing cells and the SCNI / nodal gradients: tiling and exact
// cells on lattices, shared faces on irregular clouds, linear consistency, the integration
// constraint, affine patch tests and uniform-stress equilibrium, in 2D and 3D.

#include "gsph_smoothing.h"

#include "data_missed_plane.h"
#include "data_squeezed_column.h"
#include "gsph_tensor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace GSPH;

namespace {

using Vec3 = std::array<double, 3>;

static constexpr double DX = 0.1;
static constexpr double ORIGIN[3] = {0.3, -0.2, 0.5};

struct Cloud {
  int dim = 3, n1 = 0;    // n1 = nodes per direction
  std::vector<Vec3> x;
  std::vector<std::array<int, 3>> ijk;    // lattice indices
  std::vector<double> vol, R;
  MLSNodes nodes() const
  {
    return MLSNodes{(int) x.size(), reinterpret_cast<const double(*)[3]>(x.data()), vol.data(),
                    R.data()};
  }
  const double (*xp() const)[3] { return reinterpret_cast<const double(*)[3]>(x.data()); }
  int size() const { return (int) x.size(); }
  // index distance from the block surface (0 = surface layer)
  int depth(int i) const
  {
    int d = n1;
    for (int a = 0; a < dim; ++a) d = std::min(d, std::min(ijk[i][a], n1 - 1 - ijk[i][a]));
    return d;
  }
};

Cloud make_block(int dim, int n, double R, double perturb = 0.0, unsigned seed = 1234)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Cloud c;
  c.dim = dim;
  c.n1 = n;
  const int nz = dim == 3 ? n : 1;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        Vec3 p = {ORIGIN[0] + i * DX, ORIGIN[1] + j * DX,
                  dim == 3 ? ORIGIN[2] + k * DX : ORIGIN[2]};
        for (int d = 0; d < dim; ++d) p[d] += perturb * DX * u(gen);
        c.x.push_back(p);
        c.ijk.push_back({i, j, k});
        c.vol.push_back(std::pow(DX, dim));
        c.R.push_back(R);
      }
  return c;
}

int lattice_index(const Cloud &c, int i, int j, int k)
{
  return i + c.n1 * (j + (c.dim == 3 ? c.n1 * k : 0));
}

// bound = box half-width of interior cells; surface cells (depth 0) get bound_surface
// (default: the same), e.g. DX / 2 so that their box faces stay within reach of the MLS
std::vector<VoronoiCell> all_cells(const Cloud &c, double bound, double bound_surface = 0.0)
{
  SmoothingWork work;
  std::vector<VoronoiCell> cells(c.size());
  for (int i = 0; i < c.size(); ++i) {
    const double b = c.depth(i) == 0 && bound_surface > 0.0 ? bound_surface : bound;
    EXPECT_EQ(voronoi_cell(c.dim, c.x[i].data(), c.size(), c.xp(), b, cells[i], work), VORO_OK)
        << "cell " << i;
  }
  return cells;
}

using BMatrix = std::vector<std::vector<Vec3>>;    // B[I][J]

BMatrix all_scni(const Cloud &c, const std::vector<VoronoiCell> &cells)
{
  SmoothingWork work;
  BMatrix B(c.size(), std::vector<Vec3>(c.size()));
  for (int i = 0; i < c.size(); ++i)
    EXPECT_EQ(scni_gradients(c.dim, cells[i], c.nodes(), c.R[i],
                             reinterpret_cast<double(*)[3]>(B[i].data()), work),
              MLS_OK)
        << "particle " << i;
  return B;
}

BMatrix all_nodal(const Cloud &c)
{
  SmoothingWork work;
  BMatrix B(c.size(), std::vector<Vec3>(c.size()));
  for (int i = 0; i < c.size(); ++i)
    EXPECT_EQ(nodal_gradients(c.dim, c.x[i].data(), c.nodes(), c.R[i],
                              reinterpret_cast<double(*)[3]>(B[i].data()), work),
              MLS_OK)
        << "particle " << i;
  return B;
}

// sum_J B_IJ = 0 and sum_J X_J (x) B_IJ = I for every particle
void expect_linear_consistency(const Cloud &c, const BMatrix &B)
{
  static constexpr double tol = 1e-12;
  for (int i = 0; i < c.size(); ++i) {
    double s0[3] = {0, 0, 0}, s1[3][3] = {{0}};
    for (int j = 0; j < c.size(); ++j)
      for (int a = 0; a < 3; ++a) {
        s0[a] += B[i][j][a];
        for (int b = 0; b < 3; ++b) s1[a][b] += c.x[j][a] * B[i][j][b];
      }
    for (int a = 0; a < c.dim; ++a) {
      EXPECT_NEAR(s0[a], 0.0, tol / DX) << "particle " << i << " a=" << a;
      for (int b = 0; b < c.dim; ++b)
        EXPECT_NEAR(s1[a][b], a == b ? 1.0 : 0.0, tol) << "particle " << i << " " << a << b;
    }
    if (c.dim == 2) {
      for (int j = 0; j < c.size(); ++j) EXPECT_EQ(B[i][j][2], 0.0);
    }
  }
}

// x = A X + b gives F_I = sum_J (x_J - x_I) (x) B_IJ = A for every particle
void expect_affine_patch(const Cloud &c, const BMatrix &B)
{
  const double A[3][3] = {{1.3, -0.4, 0.25}, {0.2, 0.7, -0.15}, {-0.35, 0.45, 1.1}};
  const double b[3] = {0.8, -1.7, 2.4};
  std::vector<Vec3> y(c.size());
  for (int j = 0; j < c.size(); ++j)
    for (int a = 0; a < 3; ++a) {
      y[j][a] = b[a];
      for (int k = 0; k < c.dim; ++k) y[j][a] += A[a][k] * c.x[j][k];
    }
  for (int i = 0; i < c.size(); ++i) {
    double F[3][3] = {{0}};
    for (int j = 0; j < c.size(); ++j)
      for (int a = 0; a < c.dim; ++a)
        for (int k = 0; k < c.dim; ++k) F[a][k] += (y[j][a] - y[i][a]) * B[i][j][k];
    for (int a = 0; a < c.dim; ++a)
      for (int k = 0; k < c.dim; ++k)
        EXPECT_NEAR(F[a][k], A[a][k], 1e-12) << "particle " << i << " F" << a << k;
  }
}

// N_J at a point for all J
std::vector<double> shape_at(const Cloud &c, const double p[3])
{
  std::vector<double> N(c.size());
  EXPECT_EQ(mls_shape(c.dim, p, c.nodes(), c.R[0], N.data(), nullptr), MLS_OK);
  return N;
}

bool faces_match(const CellFace &f, const CellFace &g, double tolc, double tola)
{
  for (int a = 0; a < 3; ++a)
    if (std::fabs(f.c[a] - g.c[a]) > tolc || std::fabs(f.na[a] + g.na[a]) > tola) return false;
  return true;
}

}    // namespace

/* ---------------------------------------------------------------------- Voronoi cells */

TEST(Voronoi, LatticeVolumesTileTheBlock)
{
  for (int dim : {2, 3}) {
    const int n = dim == 3 ? 6 : 10;
    const Cloud c = make_block(dim, n, 2.0 * DX);
    const auto cells = all_cells(c, 0.5 * DX);
    double sum = 0.0;
    for (int i = 0; i < c.size(); ++i) {
      sum += cells[i].volume;
      EXPECT_NEAR(cells[i].volume / std::pow(DX, dim), 1.0, 1e-12) << "dim " << dim << " " << i;
      EXPECT_NEAR(cells[i].rmax, 0.5 * std::sqrt((double) dim) * DX, 1e-15);
      // closed surface: sum_f na_f = 0, sum_f (c_f - x0) (x) na_f = V I
      double s0[3] = {0, 0, 0}, s1[3][3] = {{0}};
      for (const auto &f : cells[i].faces)
        for (int a = 0; a < 3; ++a) {
          s0[a] += f.na[a];
          for (int b = 0; b < 3; ++b) s1[a][b] += (f.c[a] - c.x[i][a]) * f.na[b];
        }
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(s0[a], 0.0, 1e-15 * DX * DX);
        for (int b = 0; b < dim; ++b)
          EXPECT_NEAR(s1[a][b] / cells[i].volume, a == b && a < dim ? 1.0 : 0.0, 1e-13);
      }
    }
    EXPECT_NEAR(sum / std::pow(n * DX, dim), 1.0, 1e-12) << "dim " << dim;
  }
}

TEST(Voronoi, InteriorLatticeCellIsExactCube)
{
  for (int dim : {2, 3}) {
    const Cloud c = make_block(dim, 6, 2.0 * DX);
    const int i = lattice_index(c, 2, 3, 2);
    VoronoiCell cell;
    ASSERT_EQ(voronoi_cell(dim, c.x[i].data(), c.size(), c.xp(), 0.5 * DX, cell), VORO_OK);
    EXPECT_NEAR(cell.volume, std::pow(DX, dim), 1e-12 * std::pow(DX, dim));
    ASSERT_EQ((int) cell.faces.size(), 2 * dim);
    int seen[3][2] = {{0}};
    for (const auto &f : cell.faces) {
      // one normal component = +-DX^(dim-1), the others exactly zero up to round-off
      int axis = -1;
      for (int a = 0; a < dim; ++a)
        if (std::fabs(f.na[a]) > 0.5 * std::pow(DX, dim - 1)) axis = a;
      ASSERT_GE(axis, 0);
      const int side = f.na[axis] > 0 ? 1 : 0;
      ++seen[axis][side];
      EXPECT_NEAR(std::fabs(f.na[axis]), std::pow(DX, dim - 1), 1e-15);
      for (int a = 0; a < 3; ++a) {
        if (a != axis) { EXPECT_NEAR(f.na[a], 0.0, 1e-17); }
        const double off = a == axis ? (side ? 0.5 : -0.5) * DX : 0.0;
        EXPECT_NEAR(f.c[a], c.x[i][a] + off, 1e-15);
      }
      // the face is owned by the neighbour across it, not by the box
      auto ijk = c.ijk[i];
      ijk[axis] += side ? 1 : -1;
      EXPECT_EQ(f.nb, lattice_index(c, ijk[0], ijk[1], ijk[2]));
    }
    for (int a = 0; a < dim; ++a) EXPECT_TRUE(seen[a][0] == 1 && seen[a][1] == 1);
  }
}

TEST(Voronoi, CornerLatticeCellHasBoxFacesOutside)
{
  for (int dim : {2, 3}) {
    const Cloud c = make_block(dim, 6, 2.0 * DX);
    const int i = lattice_index(c, 0, 5, 0);    // x-min, y-max, z-min corner
    VoronoiCell cell;
    ASSERT_EQ(voronoi_cell(dim, c.x[i].data(), c.size(), c.xp(), 0.5 * DX, cell), VORO_OK);
    ASSERT_EQ((int) cell.faces.size(), 2 * dim);
    int nbox = 0;
    for (const auto &f : cell.faces) {
      const double out[3] = {-1.0, 1.0, -1.0};    // outward directions of the block at i
      const bool outward = f.na[0] * out[0] + f.na[1] * out[1] + f.na[2] * out[2] > 0.0;
      EXPECT_EQ(f.nb == -1, outward);
      nbox += f.nb == -1;
    }
    EXPECT_EQ(nbox, dim);
  }
}

TEST(Voronoi, TwoDimensionalPrism)
{
  Cloud c = make_block(2, 10, 2.2 * DX, 0.25, 21);
  // the z coordinates of the nodes must not matter in 2D
  Cloud cz = c;
  std::mt19937 gen(4);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (auto &x : cz.x) x[2] = u(gen);
  for (int i : {lattice_index(c, 4, 5, 0), lattice_index(c, 0, 3, 0)}) {
    VoronoiCell a, b;
    ASSERT_EQ(voronoi_cell(2, c.x[i].data(), c.size(), c.xp(), DX, a), VORO_OK);
    ASSERT_EQ(voronoi_cell(2, cz.x[i].data(), cz.size(), cz.xp(), DX, b), VORO_OK);
    ASSERT_EQ(a.faces.size(), b.faces.size());
    EXPECT_NEAR(a.volume, b.volume, 1e-15);
    double area2 = 0.0;    // shoelace check of the area from the edges: A = 1/2 sum c . na
    for (size_t f = 0; f < a.faces.size(); ++f) {
      EXPECT_EQ(a.faces[f].na[2], 0.0);
      EXPECT_EQ(a.faces[f].c[2], c.x[i][2]);
      EXPECT_EQ(b.faces[f].c[2], cz.x[i][2]);
      EXPECT_EQ(a.faces[f].nb, b.faces[f].nb);
      for (int k = 0; k < 2; ++k) {
        EXPECT_NEAR(a.faces[f].c[k], b.faces[f].c[k], 1e-15);
        EXPECT_NEAR(a.faces[f].na[k], b.faces[f].na[k], 1e-15);
        area2 += (a.faces[f].c[k] - c.x[i][k]) * a.faces[f].na[k];
      }
    }
    EXPECT_NEAR(0.5 * area2, a.volume, 1e-15);
    EXPECT_GT(a.volume, 0.3 * DX * DX);
    EXPECT_LT(a.volume, 4.0 * DX * DX);
  }
}

TEST(Voronoi, SharedFacesOfIrregularCloudMatch)
{
  for (int dim : {2, 3}) {
    const int n = dim == 3 ? 6 : 10;
    const Cloud c = make_block(dim, n, 2.2 * DX, 0.25, 31 + dim);
    // bound = DX: large enough for interior cells to be exact Voronoi cells
    const auto cells = all_cells(c, DX, 0.5 * DX);
    int nmatched = 0;
    for (int i = 0; i < c.size(); ++i) {
      if (c.depth(i) < 1) continue;
      for (const auto &f : cells[i].faces) {
        ASSERT_GE(f.nb, 0) << "interior cell " << i << " clipped by its box";
        if (c.depth(f.nb) < 1) continue;
        int found = 0;
        for (const auto &g : cells[f.nb].faces)
          if (g.nb == i) {
            ++found;
            EXPECT_TRUE(faces_match(f, g, 1e-15, 1e-16))
                << "faces " << i << "/" << f.nb << " c " << f.c[0] - g.c[0] << " "
                << f.c[1] - g.c[1] << " " << f.c[2] - g.c[2] << " na " << f.na[0] + g.na[0];
          }
        EXPECT_EQ(found, 1) << "face " << i << "->" << f.nb;
        ++nmatched;
      }
    }
    EXPECT_GT(nmatched, dim == 3 ? 600 : 200);
  }
}

TEST(Voronoi, AdaptiveBoundsFindTheSurface)
{
  for (int dim : {2, 3}) {
    const int n = dim == 3 ? 6 : 10;
    const Cloud c = make_block(dim, n, 2.2 * DX, 0.25, 35 + dim);
    const auto ref = all_cells(c, DX, 0.5 * DX);    // uses the known lattice depth
    SmoothingWork work;
    for (int i = 0; i < c.size(); ++i) {
      VoronoiCell cell;
      bool surface = false;
      ASSERT_EQ(voronoi_cell_adaptive(dim, c.x[i].data(), c.size(), c.xp(), DX, 0.5 * DX, cell,
                                      work, &surface),
                VORO_OK);
      EXPECT_EQ(surface, c.depth(i) == 0) << "particle " << i;
      EXPECT_EQ(cell.volume, ref[i].volume);
      ASSERT_EQ(cell.faces.size(), ref[i].faces.size());
    }
  }
}

// voronoi_cell_deformed starts from the loose parallelepiped itself and cuts surface cells by
// the tight one afterwards; the reference is the plain construction with the box and both
// parallelepipeds as plane cuts (voronoi_cell with G, loose then tight). Sheared and stretched
// perturbed blocks, one map with det F < 0 (the parallelepiped is then set up mirrored).
// The cell of voronoi_cell_deformed the plain way: voronoi_cell within the loose
// parallelepiped (half-width 2 half), and within the tight one (half) if that one has a bound
// face; box = its frame scale. Returns whether the tight one was used (a surface cell).
static bool plane_cut_cell(int dim, const double *xi, const Cloud &c, const double Finv[9],
                           double half, double box, VoronoiCell &ref, SmoothingWork &work)
{
  double Gl[9], Gt[9];
  for (int k = 0; k < 9; ++k) Gt[k] = Finv[k] / half, Gl[k] = 0.5 * Gt[k];
  EXPECT_EQ(voronoi_cell(dim, xi, c.size(), c.xp(), box, ref, work, Gl), VORO_OK);
  bool open = false;
  for (const CellFace &f : ref.faces) open |= f.nb < 0;
  if (open) EXPECT_EQ(voronoi_cell(dim, xi, c.size(), c.xp(), box, ref, work, Gt), VORO_OK);
  return open;
}

TEST(Voronoi, DeformedCellMatchesPlaneCuts)
{
  const double Fs[2][9] = {{1.1, 0.25, -0.1, 0.05, 0.9, 0.2, 0.0, -0.15, 1.05},
                           {0.95, 0.3, 0.0, 0.2, -1.1, 0.0, 0.0, 0.0, 1.0}};
  for (int dim : {2, 3})
    for (const double *F0 : Fs) {
      double F[9];
      for (int k = 0; k < 9; ++k) F[k] = F0[k];
      if (dim == 2) F[2] = F[5] = F[6] = F[7] = 0.0, F[8] = 1.0;
      Cloud c = make_block(dim, dim == 3 ? 5 : 8, 2.2 * DX, 0.1, 77 + dim);
      for (auto &x : c.x) {
        const Vec3 y = x;
        for (int a = 0; a < dim; ++a) {
          x[a] = 0.0;
          for (int b = 0; b < dim; ++b) x[a] += F[3 * a + b] * y[b];
        }
      }
      double Finv[9];
      const double det = F[0] * (F[4] * F[8] - F[5] * F[7]) - F[1] * (F[3] * F[8] - F[5] * F[6]) +
          F[2] * (F[3] * F[7] - F[4] * F[6]);
      Finv[0] = (F[4] * F[8] - F[5] * F[7]) / det, Finv[1] = (F[2] * F[7] - F[1] * F[8]) / det;
      Finv[2] = (F[1] * F[5] - F[2] * F[4]) / det, Finv[3] = (F[5] * F[6] - F[3] * F[8]) / det;
      Finv[4] = (F[0] * F[8] - F[2] * F[6]) / det, Finv[5] = (F[2] * F[3] - F[0] * F[5]) / det;
      Finv[6] = (F[3] * F[7] - F[4] * F[6]) / det, Finv[7] = (F[1] * F[6] - F[0] * F[7]) / det;
      Finv[8] = (F[0] * F[4] - F[1] * F[3]) / det;
      const double half = 0.5 * DX;
      double box = 0.0;
      for (int a = 0; a < dim; ++a)
        box = std::max(box,
                       std::fabs(F[3 * a]) + std::fabs(F[3 * a + 1]) +
                           (dim == 3 ? std::fabs(F[3 * a + 2]) : 0.0));
      box *= 2.0 * half * 1.01;
      SmoothingWork work;
      int nsurface = 0;
      for (int i = 0; i < c.size(); ++i) {
        VoronoiCell cell, ref;
        bool surface = false;
        ASSERT_EQ(voronoi_cell_deformed(dim, c.x[i].data(), c.size(), c.xp(), Finv, half, cell,
                                        work, &surface),
                  VORO_OK);
        const bool open = plane_cut_cell(dim, c.x[i].data(), c, Finv, half, box, ref, work);
        EXPECT_EQ(surface, open) << "particle " << i;
        nsurface += surface;
        const double vol = std::pow(DX, dim);
        EXPECT_NEAR(cell.volume, ref.volume, 1e-12 * vol) << "particle " << i;
        EXPECT_NEAR(cell.rmax, ref.rmax, 1e-12 * DX);
        // the faces of both, matched by neighbour (or by normal on the bound), where not tiny
        double amax = 0.0;
        for (const CellFace &f : ref.faces)
          amax =
              std::max(amax, std::sqrt(f.na[0] * f.na[0] + f.na[1] * f.na[1] + f.na[2] * f.na[2]));
        double sum[3] = {0, 0, 0};
        for (const CellFace &f : cell.faces)
          for (int a = 0; a < 3; ++a) sum[a] += f.na[a];
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(sum[a], 0.0, 1e-12 * amax);
        for (const CellFace &f : ref.faces) {
          const double af = std::sqrt(f.na[0] * f.na[0] + f.na[1] * f.na[1] + f.na[2] * f.na[2]);
          if (af < 1e-6 * amax) continue;
          const CellFace *g = nullptr;
          for (const CellFace &h : cell.faces) {
            const double dot = h.na[0] * f.na[0] + h.na[1] * f.na[1] + h.na[2] * f.na[2];
            const double ah = std::sqrt(h.na[0] * h.na[0] + h.na[1] * h.na[1] + h.na[2] * h.na[2]);
            if (h.nb == f.nb && dot > 0.999 * af * ah) g = &h;
          }
          ASSERT_NE(g, nullptr) << "particle " << i << " face nb " << f.nb;
          for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(g->c[a], f.c[a], 1e-11 * DX);
            EXPECT_NEAR(g->na[a], f.na[a], 1e-11 * amax);
          }
        }
      }
      EXPECT_GT(nsurface, 0);
      EXPECT_LT(nsurface, c.size());
      // most surface cells are found early and cut by their tight bound then (the comparison
      // above covers that path)
      EXPECT_GT(work.tight_early, nsurface / 2) << "dim " << dim;
      EXPECT_LE(work.tight_early, nsurface);
      // and interior cells started from their nearest planes' hexahedron (prism) are among them
      EXPECT_GT(work.hex_start, 0) << "dim " << dim;
      EXPECT_LE(work.hex_start, c.size() - nsurface) << "dim " << dim;
    }
}

// A ball (disc) cut from a perturbed lattice, F = I: where its surface runs diagonally, the loose
// bound's face centres have neighbours in front of them, and a surface cell is found only after
// the nearest cuts (at a point of a remaining bound face). Every path gives the plane-cut cell:
// the same surface flag and volume, and closed faces.
TEST(Voronoi, DeformedCellEarlyPathsMatchPlaneCuts)
{
  for (int dim : {2, 3}) {
    const int nl = dim == 3 ? 9 : 15;
    Cloud block = make_block(dim, nl, 2.2 * DX, 0.15, 91 + dim);
    Cloud c = block;
    c.x.clear();
    const double mid = 0.5 * (nl - 1) * DX, rad = mid + 0.3 * DX;
    for (const Vec3 &x : block.x) {
      double r2 = 0.0;
      for (int a = 0; a < dim; ++a) r2 += (x[a] - ORIGIN[a] - mid) * (x[a] - ORIGIN[a] - mid);
      if (r2 < rad * rad) c.x.push_back(x);
    }
    const double Finv[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double half = 0.5 * DX, box = 2.0 * half * 1.01;
    SmoothingWork work;
    int nsurface = 0;
    for (int i = 0; i < c.size(); ++i) {
      VoronoiCell cell, ref;
      bool surface = false;
      ASSERT_EQ(voronoi_cell_deformed(dim, c.x[i].data(), c.size(), c.xp(), Finv, half, cell, work,
                                      &surface),
                VORO_OK);
      const bool open = plane_cut_cell(dim, c.x[i].data(), c, Finv, half, box, ref, work);
      ASSERT_EQ(surface, open) << "dim " << dim << " particle " << i;
      nsurface += surface;
      EXPECT_NEAR(cell.volume, ref.volume, 1e-12 * std::pow(DX, dim)) << "particle " << i;
      double amax = 0.0;
      for (const CellFace &f : ref.faces)
        amax = std::max(amax, std::sqrt(f.na[0] * f.na[0] + f.na[1] * f.na[1] + f.na[2] * f.na[2]));
      double sum[3] = {0, 0, 0};
      for (const CellFace &f : cell.faces)
        for (int a = 0; a < 3; ++a) sum[a] += f.na[a];
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(sum[a], 0.0, 1e-12 * amax);
    }
    // both early paths taken (2D: 35 of the 40 surface cells before any cut, 5 after the
    // nearest cuts; 3D: 139 and 23 of 162)
    EXPECT_GT(work.tight_start, 0) << "dim " << dim;
    EXPECT_GT(work.tight_early, work.tight_start) << "dim " << dim;
    EXPECT_LE(work.tight_early, nsurface) << "dim " << dim;
  }
}

// local_spacing: the mean distance to the 2 dim nearest points. A lattice compressed to 0.45 in
// y: 2 at 0.45 dx, 2 at 0.9 dx and (3D) 2 of the 4 at dx.
// A wall that holds particle centres bounds the body through them (fix gsph/wall hold
// centre): a clip plane through the bottom layer's centres leaves those cells their upper half,
// with one face on the plane (nb = -2, outward normal -y), the others whole; the gradients of
// the clipped cells stay linearly exact, and a generator just off the plane works too.
TEST(Voronoi, ClipPlaneThroughHeldCentres)
{
  for (int dim : {2, 3}) {
    Cloud c = make_block(dim, dim == 3 ? 6 : 10, 2.0 * DX);
    SmoothingWork work;
    work.clip = {0.0, -1.0, 0.0, -ORIGIN[1]};    // keep y >= ORIGIN[1]
    const double full = std::pow(DX, dim), area = std::pow(DX, dim - 1);
    std::vector<VoronoiCell> cells(c.size());
    double total = 0.0;
    for (int i = 0; i < c.size(); ++i) {
      ASSERT_EQ(voronoi_cell(dim, c.x[i].data(), c.size(), c.xp(), 0.5 * DX, cells[i], work),
                VORO_OK);
      total += cells[i].volume;
      int nclip = 0;
      for (const auto &f : cells[i].faces)
        if (f.nb == -2) {
          ++nclip;
          EXPECT_NEAR(f.na[1], -area, 1e-12 * area);
          EXPECT_NEAR(f.na[0], 0.0, 1e-15);
          EXPECT_NEAR(f.c[1], ORIGIN[1], 1e-14);
        }
      const bool held = c.ijk[i][1] == 0;
      EXPECT_EQ(nclip, held ? 1 : 0) << "cell " << i;
      EXPECT_NEAR(cells[i].volume, held ? 0.5 * full : full, 1e-12 * full) << "cell " << i;
    }
    const int layer = dim == 3 ? c.n1 * c.n1 : c.n1;
    EXPECT_NEAR(total, (c.size() - 0.5 * layer) * full, 1e-10 * full);
    expect_linear_consistency(c, all_scni(c, cells));
    expect_affine_patch(c, all_scni(c, cells));
    // a held particle a little off the plane: the cell keeps what lies above the plane
    c.x[lattice_index(c, 3, 0, dim == 3 ? 2 : 0)][1] += 1e-3 * DX;
    VoronoiCell cell;
    const int i = lattice_index(c, 3, 0, dim == 3 ? 2 : 0);
    ASSERT_EQ(voronoi_cell(dim, c.x[i].data(), c.size(), c.xp(), 0.5 * DX, cell, work), VORO_OK);
    // (about half: the cell reaches 1e-3 DX / 2 higher, its side faces tilt by 1e-3)
    EXPECT_GT(cell.volume, 0.5 * full);
    EXPECT_LT(cell.volume, 0.502 * full);
    int nclip = 0;
    for (const auto &f : cell.faces)
      if (f.nb == -2) {
        ++nclip;
        EXPECT_NEAR(f.c[1], ORIGIN[1], 1e-14);
      }
    EXPECT_EQ(nclip, 1);
  }
}

TEST(Voronoi, LocalSpacingOfCompressedLattice)
{
  for (int dim : {2, 3}) {
    Cloud c = make_block(dim, 5, 2.0 * DX);
    for (auto &x : c.x) x[1] *= 0.45;
    int centre = -1;
    for (int i = 0; i < c.size(); ++i)
      if (c.depth(i) == 2) centre = i;
    const double expect = dim == 2 ? 0.5 * (0.45 + 0.9) * DX : (0.45 + 0.9 + 1.0) / 3.0 * DX;
    EXPECT_NEAR(local_spacing(dim, c.x[centre].data(), c.size(), c.xp()), expect, 1e-15 * DX);
  }
}

// The surface-cell test of voronoi_cell_deformed is the loose parallelepiped (twice the
// deformed initial cell F_acc). Where F_acc says the material is thinner than the particles
// around are apart (here: F_acc compresses y to 0.2, the lattice only to 0.45), interior cells
// reach it and are clipped to the tight one, leaving the cells short of the body. With a
// spacing factor of 1 (the loose bound no thinner than the local spacing) interior cells stay
// whole, exactly the lattice cell, while the surface layer is still found and cut as before.
TEST(Voronoi, DeformedCellSpacingKeepsInteriorCellsWhole)
{
  for (int dim : {2, 3}) {
    Cloud c = make_block(dim, dim == 2 ? 9 : 5, 2.0 * DX);
    for (auto &x : c.x) x[1] *= 0.45;
    const double Finv[9] = {1.0, 0.0, 0.0, 0.0, 1.0 / 0.2, 0.0, 0.0, 0.0, 1.0};
    const double half = 0.5 * DX, exact = 0.45 * std::pow(DX, dim);
    SmoothingWork work;
    int clipped = 0;
    for (int i = 0; i < c.size(); ++i) {
      std::vector<Vec3> rel;
      for (int j = 0; j < c.size(); ++j)
        if (j != i)
          rel.push_back({c.x[j][0] - c.x[i][0], c.x[j][1] - c.x[i][1], c.x[j][2] - c.x[i][2]});
      const auto *xr = reinterpret_cast<const double(*)[3]>(rel.data());
      const double xi[3] = {0.0, 0.0, 0.0};
      const int n = (int) rel.size();
      VoronoiCell plain, wide;
      bool s_plain = false, s_wide = false;
      ASSERT_EQ(voronoi_cell_deformed(dim, xi, n, xr, Finv, half, plain, work, &s_plain), VORO_OK);
      ASSERT_EQ(voronoi_cell_deformed(dim, xi, n, xr, Finv, half, wide, work, &s_wide, 1.0),
                VORO_OK);
      if (c.depth(i) > 0) {
        clipped += s_plain && plain.volume < 0.99 * exact;
        EXPECT_FALSE(s_wide) << "particle " << i;
        EXPECT_NEAR(wide.volume, exact, 1e-12 * exact) << "particle " << i;
      } else {
        EXPECT_TRUE(s_wide) << "particle " << i;
        EXPECT_NEAR(wide.volume, plain.volume, 1e-12 * exact) << "particle " << i;
      }
    }
    EXPECT_GT(clipped, 0);    // the failure the option is for
  }
}

// A column squeezed to a third of its spacing whose particles alternate sideways (the sticking
// billet's centre from strain 0.5 on, recorded): its cells are long slanted strips that reach
// even the loose bound widened to the local spacing and were clipped to the tight one (0.26 of
// the particle's volume). The second try at twice that spacing closes the cell, exactly the
// Voronoi cell; refused (max_extent too small), it is the clipped surface cell again.
TEST(Voronoi, DeformedCellSecondTryClosesSlantedStrip)
{
  const int n = sizeof(SQUEEZED_NB) / sizeof(SQUEEZED_NB[0]);
  std::vector<Vec3> rel;
  for (int j = 0; j < n; ++j) rel.push_back({SQUEEZED_NB[j][0], SQUEEZED_NB[j][1], 0.0});
  const auto *xr = reinterpret_cast<const double(*)[3]>(rel.data());
  const double *F = SQUEEZED_FACC;
  double Finv[9];
  inv3(F, Finv);
  const double xi[3] = {0.0, 0.0, 0.0}, half = 0.5;    // initial spacing 1
  const double vol = F[0] * F[4] - F[1] * F[3];        // the particle's volume
  SmoothingWork work;
  VoronoiCell exact, cell, refused;
  ASSERT_EQ(voronoi_cell(2, xi, n, xr, 10.0, exact), VORO_OK);
  bool surf = true, surf_refused = false;
  ASSERT_EQ(voronoi_cell_deformed(2, xi, n, xr, Finv, half, cell, work, &surf, 1.0), VORO_OK);
  EXPECT_FALSE(surf);
  EXPECT_NEAR(cell.volume, exact.volume, 1e-12 * exact.volume);
  EXPECT_GT(exact.volume, 0.5 * vol);
  ASSERT_EQ(voronoi_cell_deformed(2, xi, n, xr, Finv, half, refused, work, &surf_refused, 1.0, 0.1),
            VORO_OK);
  EXPECT_TRUE(surf_refused);
  EXPECT_LT(refused.volume, 0.3 * vol);
}

// the deformed cell of a recorded particle (3D, candidates relative to it)
static int recorded_cell(int n, const double (*x)[3], const double *finv, double half,
                         VoronoiCell &cell, bool &surface)
{
  const double xi[3] = {0.0, 0.0, 0.0};
  SmoothingWork work;
  return voronoi_cell_deformed(3, xi, n, x, finv, half, cell, work, &surface);
}

// A recorded surface cell on which voro++ reported the tight -x plane cut without cutting:
// the cell must come back inside its tight parallelepiped, with about the lattice volume
// (it came back with 1.50e-9 instead of 1.0e-9 m^3 and blew the block up at that reset).
TEST(Voronoi, DeformedCellMissedTightPlane)
{
  VoronoiCell cell;
  bool surface = false;
  ASSERT_EQ(recorded_cell(MissedPlane::N, MissedPlane::X, MissedPlane::FINV, MissedPlane::HALF,
                          cell, surface),
            VORO_OK);
  EXPECT_TRUE(surface);
  EXPECT_NEAR(cell.volume, 1.0e-9, 0.02e-9);
  for (const CellFace &f : cell.faces)
    for (int k = 0; k < 3; ++k) {
      double y = 0.0;
      for (int b = 0; b < 3; ++b) y += MissedPlane::FINV[3 * k + b] * f.c[b];
      EXPECT_LE(std::fabs(y), MissedPlane::HALF * (1.0 + 1e-9));
    }
}

// A recorded interior cell on which voro++ reported a bisector cut without cutting: the cell
// must be the Voronoi cell, every face centroid no closer to a candidate than to the generator.
TEST(Voronoi, DeformedCellMissedBisector)
{
  VoronoiCell cell;
  bool surface = true;
  ASSERT_EQ(recorded_cell(MissedBisector::N, MissedBisector::X, MissedBisector::FINV,
                          MissedBisector::HALF, cell, surface),
            VORO_OK);
  EXPECT_FALSE(surface);
  const double s0 = 2.0 * MissedBisector::HALF;
  EXPECT_NEAR(cell.volume, s0 * s0 * s0, 0.05 * s0 * s0 * s0);
  double worst = -1.0;    // largest |c|^2 - |c - x_j|^2 over faces and candidates
  for (const CellFace &f : cell.faces)
    for (int j = 0; j < MissedBisector::N; ++j) {
      double a = 0.0, b = 0.0;
      for (int k = 0; k < 3; ++k) {
        a += f.c[k] * f.c[k];
        b += (f.c[k] - MissedBisector::X[j][k]) * (f.c[k] - MissedBisector::X[j][k]);
      }
      worst = std::max(worst, (a - b) / (s0 * s0));
    }
  EXPECT_LE(worst, 1e-9);
}

// cells pullback: the cell among the lattice's points (the pulled-back frame) mapped by F is a
// closed cell of the deformed points x = F y with volume J V, and gives linearly consistent
// SCNI gradients among them; a half-space of the current frame cuts it there
TEST(Voronoi, PulledBackCellMappedForward)
{
  for (int dim : {2, 3}) {
    const double F[9] = {2.5,
                         1.2,
                         dim == 3 ? 0.3 : 0.0,
                         -0.2,
                         0.3,
                         dim == 3 ? -0.1 : 0.0,
                         dim == 3 ? 0.4 : 0.0,
                         dim == 3 ? 0.2 : 0.0,
                         dim == 3 ? 0.8 : 1.0};
    const double J = det3(F);
    const Cloud lat = make_block(dim, 6, 2.0 * DX);
    const int i = lattice_index(lat, 2, 3, dim == 3 ? 2 : 0);
    Cloud cur = lat;    // deformed points, relative to particle i
    std::vector<Vec3> rel(lat.size());
    for (int j = 0; j < lat.size(); ++j) {
      for (int a = 0; a < 3; ++a) rel[j][a] = lat.x[j][a] - lat.x[i][a];
      for (int a = 0; a < 3; ++a)
        cur.x[j][a] = F[3 * a] * rel[j][0] + F[3 * a + 1] * rel[j][1] + F[3 * a + 2] * rel[j][2];
      cur.R[j] = 5.0 * DX;    // covers the stretched cell's face centroids
    }
    std::vector<Vec3> others;    // the candidates of particle i in the current frame
    for (int j = 0; j < cur.size(); ++j)
      if (j != i) others.push_back(cur.x[j]);
    const auto *xo = reinterpret_cast<const double(*)[3]>(others.data());
    VoronoiCell cell;
    SmoothingWork work;
    ASSERT_EQ(voronoi_cell_pulled_back(dim, (int) others.size(), xo, F, 0.5 * DX, cell, work),
              VORO_OK);
    EXPECT_NEAR(cell.volume, J * std::pow(DX, dim), 1e-14);
    double s[3] = {0, 0, 0}, cmax = 0.0;
    for (const auto &f : cell.faces) {
      for (int a = 0; a < 3; ++a) s[a] += f.na[a];
      cmax = std::max(cmax, std::sqrt(f.c[0] * f.c[0] + f.c[1] * f.c[1] + f.c[2] * f.c[2]));
    }
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(s[a], 0.0, 1e-14) << "closed, a=" << a;
    EXPECT_GE(cell.rmax, cmax);
    std::vector<Vec3> B(cur.size());
    ASSERT_EQ(scni_gradients(dim, cell, cur.nodes(), cur.R[i],
                             reinterpret_cast<double(*)[3]>(B.data()), work),
              MLS_OK);
    double s0[3] = {0, 0, 0}, s1[3][3] = {{0}};
    for (int j = 0; j < cur.size(); ++j)
      for (int a = 0; a < 3; ++a) {
        s0[a] += B[j][a];
        for (int b = 0; b < 3; ++b) s1[a][b] += cur.x[j][a] * B[j][b];
      }
    for (int a = 0; a < dim; ++a) {
      EXPECT_NEAR(s0[a], 0.0, 1e-11);
      for (int b = 0; b < dim; ++b) EXPECT_NEAR(s1[a][b], a == b ? 1.0 : 0.0, 1e-12);
    }
    // a half-space n . x <= c of the current frame cuts the mapped cell there
    const double n[3] = {0.6, -0.8, 0.0}, c = 0.02;
    work.clip = {n[0], n[1], n[2], c};
    ASSERT_EQ(voronoi_cell_pulled_back(dim, (int) others.size(), xo, F, 0.5 * DX, cell, work),
              VORO_OK);
    EXPECT_LT(cell.volume, J * std::pow(DX, dim));
    int nclip = 0;
    for (const auto &f : cell.faces) {
      EXPECT_LE(n[0] * f.c[0] + n[1] * f.c[1] + n[2] * f.c[2], c + 1e-12);
      if (f.nb != -2) continue;
      ++nclip;
      const double len = std::sqrt(f.na[0] * f.na[0] + f.na[1] * f.na[1] + f.na[2] * f.na[2]);
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(f.na[a] / len, n[a], 1e-12);
      EXPECT_NEAR(n[0] * f.c[0] + n[1] * f.c[1] + n[2] * f.c[2], c, 1e-12);
    }
    EXPECT_EQ(nclip, 1);
  }
}

TEST(Voronoi, UnitIndependent)
{
  // the same cloud in a unit 1e-4 smaller gives the same cells, scaled (voro++'s absolute
  // tolerance must not leak through)
  static constexpr double s = 1e-4;
  const Cloud c = make_block(3, 6, 2.2 * DX, 0.25, 41);
  Cloud cs = c;
  for (auto &x : cs.x)
    for (double &v : x) v *= s;
  for (int i : {0, lattice_index(c, 2, 3, 1), lattice_index(c, 5, 5, 4)}) {
    VoronoiCell a, b;
    ASSERT_EQ(voronoi_cell(3, c.x[i].data(), c.size(), c.xp(), DX, a), VORO_OK);
    ASSERT_EQ(voronoi_cell(3, cs.x[i].data(), cs.size(), cs.xp(), s * DX, b), VORO_OK);
    EXPECT_NEAR(b.volume / (s * s * s * a.volume), 1.0, 1e-12);
    EXPECT_NEAR(b.rmax / (s * a.rmax), 1.0, 1e-12);
    ASSERT_EQ(a.faces.size(), b.faces.size());
    for (size_t f = 0; f < a.faces.size(); ++f) EXPECT_EQ(a.faces[f].nb, b.faces[f].nb);
  }
}

TEST(Voronoi, SelfAndCoincidentNodes)
{
  const Cloud c = make_block(3, 4, 2.0 * DX);
  const int i = lattice_index(c, 1, 2, 1);
  std::vector<Vec3> others;
  for (int j = 0; j < c.size(); ++j)
    if (j != i) others.push_back(c.x[j]);
  VoronoiCell a, b;
  ASSERT_EQ(voronoi_cell(3, c.x[i].data(), c.size(), c.xp(), 0.5 * DX, a), VORO_OK);
  ASSERT_EQ(voronoi_cell(3, c.x[i].data(), (int) others.size(),
                         reinterpret_cast<const double(*)[3]>(others.data()), 0.5 * DX, b),
            VORO_OK);
  EXPECT_EQ(a.volume, b.volume);
  EXPECT_EQ(a.faces.size(), b.faces.size());

  // xi twice among the candidates: two coincident particles
  std::vector<Vec3> dup = c.x;
  dup.push_back(c.x[i]);
  EXPECT_EQ(voronoi_cell(3, c.x[i].data(), (int) dup.size(),
                         reinterpret_cast<const double(*)[3]>(dup.data()), 0.5 * DX, a),
            VORO_COINCIDENT);
  // a distinct node almost on top of xi
  dup.back()[1] += 1e-12 * DX;
  EXPECT_EQ(voronoi_cell(3, c.x[i].data(), (int) dup.size(),
                         reinterpret_cast<const double(*)[3]>(dup.data()), 0.5 * DX, a),
            VORO_COINCIDENT);
  EXPECT_EQ(voronoi_cell(3, c.x[i].data(), c.size(), c.xp(), 0.0, a), VORO_BAD_INPUT);
  EXPECT_EQ(voronoi_cell(4, c.x[i].data(), c.size(), c.xp(), DX, a), VORO_BAD_INPUT);
  // an isolated particle gets its box
  ASSERT_EQ(voronoi_cell(3, c.x[i].data(), 1, c.xp() + i, 0.5 * DX, a), VORO_OK);
  EXPECT_NEAR(a.volume, DX * DX * DX, 1e-15);
  for (const auto &f : a.faces) EXPECT_EQ(f.nb, -1);
}

/* ---------------------------------------------------------------------- SCNI */

TEST(SCNI, LinearConsistencyLattice)
{
  for (int dim : {2, 3}) {
    const Cloud c = make_block(dim, dim == 3 ? 6 : 10, 2.0 * DX);
    expect_linear_consistency(c, all_scni(c, all_cells(c, 0.5 * DX)));
  }
}

TEST(SCNI, LinearConsistencyPerturbed)
{
  for (int dim : {2, 3}) {
    const Cloud c = make_block(dim, dim == 3 ? 6 : 10, 2.2 * DX, 0.25, 51 + dim);
    // surface cells are clipped by their boxes; consistency holds for any closed cell
    expect_linear_consistency(c, all_scni(c, all_cells(c, DX, 0.5 * DX)));
    expect_linear_consistency(c, all_scni(c, all_cells(c, 0.5 * DX)));
  }
}

TEST(SCNI, AffinePatch)
{
  for (int dim : {2, 3}) {
    const int n = dim == 3 ? 6 : 10;
    const Cloud lat = make_block(dim, n, 2.0 * DX);
    expect_affine_patch(lat, all_scni(lat, all_cells(lat, 0.5 * DX)));
    const Cloud irr = make_block(dim, n, 2.2 * DX, 0.25, 61 + dim);
    expect_affine_patch(irr, all_scni(irr, all_cells(irr, DX, 0.5 * DX)));
  }
}

// sum_I V_I B_IJ equals the integral of N_J over the box faces (the body's boundary on a
// lattice); zero for nodes whose support does not reach the boundary.
TEST(SCNI, IntegrationConstraintLattice)
{
  for (int dim : {2, 3}) {
    const Cloud c = make_block(dim, dim == 3 ? 6 : 10, 2.0 * DX);
    const auto cells = all_cells(c, 0.5 * DX);
    const BMatrix B = all_scni(c, cells);
    std::vector<Vec3> lhs(c.size(), Vec3{0, 0, 0}), rhs(c.size(), Vec3{0, 0, 0});
    for (int i = 0; i < c.size(); ++i) {
      for (int j = 0; j < c.size(); ++j)
        for (int a = 0; a < 3; ++a) lhs[j][a] += cells[i].volume * B[i][j][a];
      for (const auto &f : cells[i].faces) {
        if (f.nb != -1) continue;
        const auto N = shape_at(c, f.c);
        for (int j = 0; j < c.size(); ++j)
          for (int a = 0; a < 3; ++a) rhs[j][a] += N[j] * f.na[a];
      }
    }
    const double tol = 1e-12 * std::pow(DX, dim - 1);
    int ninterior = 0;
    for (int j = 0; j < c.size(); ++j) {
      // support of J (R = 2 DX) misses the box faces at DX/2 outside the surface nodes
      const bool interior = c.depth(j) >= 2;
      ninterior += interior;
      for (int a = 0; a < dim; ++a) {
        EXPECT_NEAR(lhs[j][a], rhs[j][a], tol) << "node " << j << " a=" << a;
        if (interior) {
          EXPECT_EQ(rhs[j][a], 0.0);
          EXPECT_NEAR(lhs[j][a], 0.0, tol) << "interior node " << j;
        } else {
          EXPECT_GT(std::fabs(rhs[0][0]), 1e3 * tol);    // the check is not vacuous
        }
      }
    }
    EXPECT_EQ(ninterior, dim == 3 ? 8 : 36);
  }
}

TEST(SCNI, IntegrationConstraintPerturbedDeepNodes)
{
  for (int dim : {2, 3}) {
    const int n = dim == 3 ? 8 : 12;
    const Cloud c = make_block(dim, n, 2.2 * DX, 0.25, 71 + dim);
    const auto cells = all_cells(c, DX, 0.5 * DX);
    const BMatrix B = all_scni(c, cells);
    const double tol = 1e-12 * std::pow(DX, dim - 1);
    int ndeep = 0;
    for (int j = 0; j < c.size(); ++j) {
      // deep: every face centroid in the support of J belongs to an interior-interior face
      // pair (exact Voronoi facets, shared, see SharedFacesOfIrregularCloudMatch)
      bool deep = true;
      for (int i = 0; i < c.size() && deep; ++i)
        for (const auto &f : cells[i].faces) {
          double r2 = 0.0;
          for (int a = 0; a < dim; ++a) r2 += std::pow(f.c[a] - c.x[j][a], 2);
          if (r2 < c.R[j] * c.R[j] && (c.depth(i) < 1 || f.nb < 0 || c.depth(f.nb) < 1)) {
            deep = false;
            break;
          }
        }
      if (!deep) continue;
      ++ndeep;
      double lhs[3] = {0, 0, 0};
      for (int i = 0; i < c.size(); ++i)
        for (int a = 0; a < 3; ++a) lhs[a] += cells[i].volume * B[i][j][a];
      for (int a = 0; a < dim; ++a) EXPECT_NEAR(lhs[a], 0.0, tol) << "node " << j << " a=" << a;
    }
    EXPECT_GE(ndeep, dim == 3 ? 4 : 16);
  }
}

// f_J = sum_I V_I sigma . B_IJ: zero on interior nodes of a lattice, zero in total always
TEST(SCNI, UniformStressEquilibrium)
{
  const double sig[3][3] = {{2.0, 0.7, -0.4}, {0.7, -1.3, 0.9}, {-0.4, 0.9, 0.6}};
  for (int dim : {2, 3}) {
    const int n = dim == 3 ? 6 : 10;
    for (double perturb : {0.0, 0.05, 0.25}) {
      const Cloud c = make_block(dim, n, 2.2 * DX, perturb, 81 + dim);
      const auto cells = all_cells(c, perturb > 0 ? DX : 0.5 * DX, 0.5 * DX);
      const BMatrix B = all_scni(c, cells);
      const double tol = 1e-12 * std::pow(DX, dim - 1);
      double total[3] = {0, 0, 0}, fmax = 0.0;
      for (int j = 0; j < c.size(); ++j) {
        double f[3] = {0, 0, 0};
        for (int i = 0; i < c.size(); ++i)
          for (int a = 0; a < dim; ++a)
            for (int b = 0; b < dim; ++b) f[a] += cells[i].volume * sig[a][b] * B[i][j][b];
        for (int a = 0; a < dim; ++a) {
          total[a] += f[a];
          fmax = std::max(fmax, std::fabs(f[a]));
          // lattice: R = 2.2 DX misses the boundary from depth 2 (2.5 DX away)
          if (perturb == 0.0 && c.depth(j) >= 2) { EXPECT_NEAR(f[a], 0.0, tol) << "node " << j; }
        }
      }
      EXPECT_GT(fmax, 1e-3 * std::pow(DX, dim - 1));    // surface nodes carry the traction
      for (int a = 0; a < dim; ++a) EXPECT_NEAR(total[a], 0.0, tol * c.size());
    }
  }
}

TEST(SCNI, ReportsMissingNodes)
{
  for (int dim : {2, 3}) {
    const Cloud c = make_block(dim, 6, 2.0 * DX);
    const int i = lattice_index(c, 2, 2, 2);
    VoronoiCell cell;
    ASSERT_EQ(voronoi_cell(dim, c.x[i].data(), c.size(), c.xp(), 0.5 * DX, cell), VORO_OK);
    // give the MLS only the generator and its +x neighbour
    Cloud few = c;
    few.x = {c.x[i], c.x[lattice_index(c, 3, 2, 2)]};
    few.vol.resize(2);
    few.R.resize(2);
    std::vector<Vec3> B(2, Vec3{1, 1, 1});
    SmoothingWork work;
    double dist = -1.0;
    EXPECT_EQ(scni_gradients(dim, cell, few.nodes(), 2.0 * DX,
                             reinterpret_cast<double(*)[3]>(B.data()), work, &dist),
              MLS_TOO_FEW);
    EXPECT_NEAR(dist, 0.5 * DX, 1e-15);    // all face centroids of the cube are DX/2 away
    EXPECT_EQ(work.bad_face_dist, dist);
    for (const auto &b : B) EXPECT_TRUE(b[0] == 0.0 && b[1] == 0.0 && b[2] == 0.0);
  }
}

/* ---------------------------------------------------------------------- nodal integration */

TEST(Nodal, LinearConsistencyAndAffinePatch)
{
  for (int dim : {2, 3}) {
    const int n = dim == 3 ? 6 : 10;
    const Cloud lat = make_block(dim, n, 2.0 * DX);
    const BMatrix Bl = all_nodal(lat);
    expect_linear_consistency(lat, Bl);
    expect_affine_patch(lat, Bl);
    const Cloud irr = make_block(dim, n, 2.2 * DX, 0.25, 91 + dim);
    const BMatrix Bi = all_nodal(irr);
    expect_linear_consistency(irr, Bi);
    expect_affine_patch(irr, Bi);
  }
}

TEST(Nodal, DiffersFromSCNIOnIrregularCloud)
{
  // sanity: the two options are genuinely different operators
  const Cloud c = make_block(3, 6, 2.2 * DX, 0.25, 101);
  const BMatrix Bn = all_nodal(c);
  const BMatrix Bs = all_scni(c, all_cells(c, DX, 0.5 * DX));
  double diff = 0.0;
  for (int i = 0; i < c.size(); ++i)
    for (int j = 0; j < c.size(); ++j)
      for (int a = 0; a < 3; ++a) diff = std::max(diff, std::fabs(Bn[i][j][a] - Bs[i][j][a]));
  EXPECT_GT(diff, 0.1);
}

/* ---------------------------------------------------------------------- cost */

// Not an acceptance test: measures voronoi_cell + scni_gradients per particle as the LAMMPS
// glue calls them (candidates = neighbours within 3 DX in coordinates relative to the
// particle, R = hs = 2 DX; bound = DX/2 on the lattice, DX on the perturbed cloud; SCNI on the
// candidates that reach a face centroid). Reports
// the best of several repetitions (the machine may be shared).
TEST(Cost, VoronoiPlusScniPerParticle3D)
{
  for (double perturb : {0.0, 0.05, 0.25}) {
    const Cloud c = make_block(3, 11, 2.0 * DX, perturb, 111);
    const double bound = perturb > 0 ? DX : 0.5 * DX;
    // candidate lists of the interior particles, built once
    std::vector<std::vector<Vec3>> rel;
    for (int i = 0; i < c.size(); ++i) {
      if (c.depth(i) < 4) continue;
      rel.emplace_back();
      for (int j = 0; j < c.size(); ++j) {
        const Vec3 d = {c.x[j][0] - c.x[i][0], c.x[j][1] - c.x[i][1], c.x[j][2] - c.x[i][2]};
        if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < 9.0 * DX * DX) rel.back().push_back(d);
      }
    }
    const int nmax = 200;
    const std::vector<double> vol(nmax, DX * DX * DX), R(nmax, 2.0 * DX);
    std::vector<Vec3> B(nmax), kept(nmax);
    SmoothingWork work;
    VoronoiCell cell;
    const double zero[3] = {0, 0, 0};
    double best_voro = 1e30, best_scni = 1e30;
    long ncand = 0, nfaces = 0;
    for (int rep = 0; rep < 10; ++rep) {
      double t_voro = 0.0, t_scni = 0.0;
      ncand = nfaces = 0;
      for (const auto &r : rel) {
        ASSERT_LE((int) r.size(), nmax);
        const MLSNodes nodes{(int) r.size(), reinterpret_cast<const double(*)[3]>(r.data()),
                             vol.data(), R.data()};
        const auto t0 = std::chrono::steady_clock::now();
        ASSERT_EQ(voronoi_cell(3, zero, nodes.n, nodes.x, bound, cell, work), VORO_OK);
        // the glue keeps only the candidates whose kernel reaches a face centroid
        double cmax = 0.0;
        for (const auto &f : cell.faces)
          cmax = std::max(cmax, std::sqrt(f.c[0] * f.c[0] + f.c[1] * f.c[1] + f.c[2] * f.c[2]));
        int m = 0;
        for (int j = 0; j < nodes.n; ++j) {
          const Vec3 &d = r[j];
          const double lim = cmax + 2.0 * DX;
          if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < lim * lim) kept[m++] = d;
        }
        const MLSNodes near{m, reinterpret_cast<const double(*)[3]>(kept.data()), vol.data(),
                            R.data()};
        const auto t1 = std::chrono::steady_clock::now();
        ASSERT_EQ(
            scni_gradients(3, cell, near, 2.0 * DX, reinterpret_cast<double(*)[3]>(B.data()), work),
            MLS_OK);
        const auto t2 = std::chrono::steady_clock::now();
        t_voro += std::chrono::duration<double, std::micro>(t1 - t0).count();
        t_scni += std::chrono::duration<double, std::micro>(t2 - t1).count();
        ncand += m;
        nfaces += (long) cell.faces.size();
      }
      best_voro = std::min(best_voro, t_voro / rel.size());
      best_scni = std::min(best_scni, t_scni / rel.size());
    }
    std::printf("[cost] perturb %.2f: %.0f candidates, %.1f faces: voronoi_cell %.2f us, "
                "scni_gradients %.2f us per particle\n",
                perturb, (double) ncand / rel.size(), (double) nfaces / rel.size(), best_voro,
                best_scni);
    EXPECT_EQ(rel.size(), 27u);
  }
}
