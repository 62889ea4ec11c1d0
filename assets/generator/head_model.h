#pragma once
// The bundled head as a model: a sculpted rest surface (a signed distance field: skull, face,
// jaw, nose, lips, brow, cheekbones, ears, neck) sampled by rays from a point inside the head,
// with two eyelid openings and a mouth opening cut into the sampling grid as slits, a mouth
// cavity behind the lips, eyeballs and a tongue. The targets (head_targets.cpp) move this rest
// state; the texture (head_texture.cpp) paints it.
//
// Coordinates: metres, +y up, +z out of the face, +x the head's left (the subject's left, as
// ARKit's "Left" names).
#include <array>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace sparsemorph::assets::head {

using glm::dvec3;

enum class Part : std::uint8_t { Skin, Cavity, Eyeball, Tongue };

struct VertexRole {
  Part part = Part::Skin;
  int row = -1;         // skin grid row (the slit row for cavity edge copies)
  int column = -1;      // skin grid column; cavity: the skin column its loop hangs from
  bool lower = false;   // skin: the lower copy of a slit vertex; below the line it opens
  int eye = -1;         // eyeballs and lid vertices: 0 left, 1 right
  double beta = 0.0;    // cavity: 0 at the upper lip, pi at the back, 2 pi at the lower lip
  int original = -1;    // cavity vertices on the lips copy this skin vertex's position exactly
};

// How far one eye's lids are open: the edges' rest offsets from the slit row scaled by `upper`
// and `lower`, then moved toward the line where they meet when closed by `close` (1 = shut).
struct LidPose {
  double upper = 1.0;
  double lower = 1.0;
  double close = 0.0;
};

struct Eye {
  dvec3 centre{0.0};
  double radius = 0.0;
  int innerColumn = 0;  // the slit's corner columns (shared by both lids)
  int outerColumn = 0;
};

struct HeadModel {
  int columns = 0;  // around the head; the uv seam at the back adds one duplicated column
  int rows = 0;     // pole to pole, poles excluded
  int eyeRow = 0;
  int mouthRow = 0;
  int mouthLeftCorner = 0;   // column; the right corner is columns - it
  std::array<Eye, 2> eyes;   // 0: left (+x), 1: right
  dvec3 tongueCentre{0.0};
  dvec3 tongueRadii{0.0};

  std::vector<VertexRole> roles;  // one per render vertex
  std::vector<glm::vec2> uvs;
  std::vector<std::uint32_t> indices;  // counter-clockwise seen from outside (or from the cavity)
  std::vector<dvec3> rest;
  std::vector<dvec3> restNormals;
  std::vector<std::int32_t> lowerCopies;  // per grid slot (row * (columns + 1) + column): a slit's lower copy, or -1

  // Render vertex of the skin grid; `lowerSide` picks a slit's lower copy.
  std::uint32_t skin(int row, int column, bool lowerSide = false) const;
  double phi(int column) const;  // angle around +y from +z (the face), positive toward +x
  double theta(int row) const;   // angle from +y
  bool inSlit(int row, int column) const;  // strictly between a slit's corners on its row
  dvec3 origin() const;          // where the sampling rays start
};

HeadModel buildHeadModel();

// The rest positions with one eye's lid band re-sampled for `pose`: eyelids that slide over the
// eyeball. Every vertex outside that lid band keeps its rest position bit for bit.
std::vector<dvec3> posedLids(const HeadModel& model, int eye, const LidPose& pose);

// Signed distance (approximate, negative inside) to the rest head surface.
double headDistance(const dvec3& p);

// A smooth bump, 1 at `centre`, exactly 0 outside the ellipsoid of semi-axes `radii`.
double bump(const dvec3& p, const dvec3& centre, const dvec3& radii);
double smoothstep(double edge0, double edge1, double x);

}  // namespace sparsemorph::assets::head
