#pragma once
// The glTF accessor reader: every accessor the loader uses is read here with bounds checks
// (byteOffset, byteStride, sparse substitution, normalized integers; glTF 2.0 "Accessors",
// KHR_mesh_quantization), so that a bad file is an error naming the accessor, never a crash.
#include <cmath>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>
#include <tiny_gltf.h>

#include "assets/host_budget.h"
#include "sparsemorph/error.h"
#include "sparsemorph/morph/morph_mesh.h"

namespace sparsemorph::gltf {

inline constexpr std::uint64_t kMaxAccessorElements = MeshLimits::maxVertices * 4ull;


inline int componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

inline const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    default: return "a matrix or unknown type";
  }
}

inline int componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// One component as float. Normalized integers map to [-1, 1] or [0, 1] (spec "Animations",
// KHR_mesh_quantization: signed c / (2^(b-1) - 1) clamped at -1, unsigned c / (2^b - 1)).
inline float readComponent(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(v / 127.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0f : static_cast<float>(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0f, -1.0f) : static_cast<float>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0f : static_cast<float>(v);
    }
    default: return 0.0f;
  }
}

inline std::uint32_t readIndex(const unsigned char* p, int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

class GltfReader {
 public:
  GltfReader(const tinygltf::Model& model, std::string file, HostBudget& budget)
      : model_(model), file_(std::move(file)), budget_(budget) {}

  [[noreturn]] void fail(const std::string& what) const { throw Error(file_ + ": " + what); }

  // count x components floats of a float or (normalized) integer accessor of the given type.
  std::vector<float> readFloats(int index, int type, const std::string& role) const {
    const tinygltf::Accessor& a = floatAccessor(index, type, role);
    const std::string where = label(index, role);
    const int comps = componentCount(type);
    reserve(a, std::uint64_t(comps) * sizeof(float), where);
    std::vector<float> out(a.count * comps, 0.0f);
    forEachElement(a, where, [&](std::size_t i, const unsigned char* p) {
      for (int c = 0; c < comps; ++c) {
        out[i * comps + c] = readComponent(p + c * componentSize(a.componentType), a.componentType, a.normalized);
      }
    });
    for (std::size_t i = 0; i < out.size(); ++i) checkFinite(out[i], where, i / comps, i % comps);
    return out;
  }

  // The nonzero elements of a VEC3 accessor as (element, value), elements increasing: what a
  // morph target's deltas are. A sparse accessor without a bufferView (how exporters write
  // targets: zeros but for the listed elements) is read from its sparse part alone, with no
  // array of `count` elements and only its listed elements charged to the budget.
  std::vector<std::pair<std::uint32_t, glm::vec3>> readNonzeroVec3(int index, const std::string& role) const {
    const tinygltf::Accessor& a = floatAccessor(index, TINYGLTF_TYPE_VEC3, role);
    const std::string where = label(index, role);
    std::vector<std::pair<std::uint32_t, glm::vec3>> out;
    const auto keep = [&out](std::uint32_t element, const glm::vec3& v) {
      if (v.x != 0.0f || v.y != 0.0f || v.z != 0.0f) out.emplace_back(element, v);
    };
    if (a.bufferView >= 0 || !a.sparse.isSparse) {
      const std::vector<float> dense = readFloats(index, TINYGLTF_TYPE_VEC3, role);
      for (std::size_t i = 0; i < a.count; ++i) keep(std::uint32_t(i), {dense[3 * i], dense[3 * i + 1], dense[3 * i + 2]});
      return out;
    }
    budget_.charge(std::uint64_t(std::max(a.sparse.count, 0)) * (sizeof(std::uint32_t) + sizeof(glm::vec3)),
                   where + " (" + std::to_string(std::max(a.sparse.count, 0)) + " sparse elements)");
    out.reserve(static_cast<std::size_t>(std::max(a.sparse.count, 0)));
    forEachElement(a, where, [&](std::size_t i, const unsigned char* p) {  // the sparse part alone
      glm::vec3 v;
      for (int c = 0; c < 3; ++c) {
        v[c] = readComponent(p + c * componentSize(a.componentType), a.componentType, a.normalized);
        checkFinite(v[c], where, i, std::size_t(c));
      }
      keep(std::uint32_t(i), v);
    });
    return out;
  }

  std::vector<std::uint32_t> readIndices(int index, const std::string& role) const {
    const tinygltf::Accessor& a = accessor(index, role);
    const std::string where = label(index, role);
    if (a.type != TINYGLTF_TYPE_SCALAR) fail(where + " has type " + typeName(a.type) + ", expected SCALAR");
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      fail(where + " has component type " + std::to_string(a.componentType) +
           "; indices must be unsigned byte, short or int");
    }
    reserve(a, sizeof(std::uint32_t), where);
    std::vector<std::uint32_t> out(a.count, 0);
    forEachElement(a, where, [&](std::size_t i, const unsigned char* p) { out[i] = readIndex(p, a.componentType); });
    return out;
  }

  std::size_t count(int index, const std::string& role) const { return accessor(index, role).count; }

  static std::string label(int index, const std::string& role) {
    return "accessor " + std::to_string(index) + " (" + role + ")";
  }

 private:
  // A float or (normalized) integer accessor of `type`, or an Error saying what it is instead.
  const tinygltf::Accessor& floatAccessor(int index, int type, const std::string& role) const {
    const tinygltf::Accessor& a = accessor(index, role);
    const std::string where = label(index, role);
    if (a.type != type) {
      fail(where + " has type " + typeName(a.type) + ", expected " + typeName(type));
    }
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT || componentSize(a.componentType) == 0) {
      fail(where + " has unsupported component type " + std::to_string(a.componentType) +
           " (float, or normalized / unnormalized byte or short)");
    }
    return a;
  }

  void checkFinite(float value, const std::string& where, std::size_t element, std::size_t component) const {
    if (std::isfinite(value)) return;
    std::ostringstream s;
    s << where << ": element " << element << " component " << component << " is " << value;
    fail(s.str());
  }

  const tinygltf::Accessor& accessor(int index, const std::string& role) const {
    if (index < 0 || static_cast<std::size_t>(index) >= model_.accessors.size()) {
      fail(label(index, role) + " does not exist (the file has " + std::to_string(model_.accessors.size()) +
           " accessors)");
    }
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(index)];
    if (a.count > kMaxAccessorElements) {
      fail(label(index, role) + " claims " + std::to_string(a.count) + " elements, more than the limit of " +
           std::to_string(kMaxAccessorElements));
    }
    return a;
  }

  // The bytes [offset, offset + size) of a buffer view, checked against the view and its buffer.
  const unsigned char* viewBytes(int viewIndex, std::uint64_t offset, std::uint64_t size,
                                 const std::string& where) const {
    if (viewIndex < 0 || static_cast<std::size_t>(viewIndex) >= model_.bufferViews.size()) {
      fail(where + " refers to bufferView " + std::to_string(viewIndex) + ", which does not exist");
    }
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(viewIndex)];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= model_.buffers.size()) {
      fail(where + ": bufferView " + std::to_string(viewIndex) + " refers to buffer " + std::to_string(view.buffer) +
           ", which does not exist");
    }
    const std::vector<unsigned char>& data = model_.buffers[static_cast<std::size_t>(view.buffer)].data;
    if (view.byteOffset > data.size() || view.byteLength > data.size() - view.byteOffset) {
      fail(where + ": bufferView " + std::to_string(viewIndex) + " (bytes " + std::to_string(view.byteOffset) + " to " +
           std::to_string(view.byteOffset + view.byteLength) + ") lies outside buffer " + std::to_string(view.buffer) +
           " of " + std::to_string(data.size()) + " bytes");
    }
    if (offset > view.byteLength || size > view.byteLength - offset) {  // no sum that could wrap
      const std::string end = size > UINT64_MAX - offset ? "past 2^64" : std::to_string(offset + size);
      fail(where + " reads bytes " + std::to_string(offset) + " to " + end + " of bufferView " +
           std::to_string(viewIndex) + ", which has " + std::to_string(view.byteLength));
    }
    return data.data() + view.byteOffset + offset;
  }

  // A view's byteStride: 0 (tightly packed) or 4..252 (glTF 2.0, bufferView.byteStride), so
  // that count x stride cannot wrap.
  std::uint64_t strideOf(std::size_t view, const std::string& where) const {
    const std::uint64_t stride = view < model_.bufferViews.size() ? model_.bufferViews[view].byteStride : 0;
    if (stride != 0 && (stride < 4 || stride > 252)) {
      fail(where + ": bufferView " + std::to_string(view) + " has byteStride " + std::to_string(stride) +
           " (glTF allows 4 to 252)");
    }
    return stride;
  }

  // Before a read allocates: the elements the accessor's view must hold are there, and the
  // decoded values fit the asset's host budget (an accessor without a view is zeros: a small
  // file may declare many).
  void reserve(const tinygltf::Accessor& a, std::uint64_t bytesPerElement, const std::string& where) const {
    const std::uint64_t elementSize = std::uint64_t(componentSize(a.componentType)) * componentCount(a.type);
    if (a.bufferView >= 0 && a.count > 0 && elementSize > 0) {
      const std::size_t view = static_cast<std::size_t>(a.bufferView);
      const std::uint64_t declared = strideOf(view, where);
      viewBytes(a.bufferView, a.byteOffset, (a.count - 1) * std::max(declared, elementSize) + elementSize, where);
    }
    budget_.charge(std::uint64_t(a.count) * bytesPerElement, where + " (" + std::to_string(a.count) + " elements)");
  }

  template <typename Fn>
  void forEachElement(const tinygltf::Accessor& a, const std::string& where, Fn&& fn) const {
    const std::uint64_t elementSize = std::uint64_t(componentSize(a.componentType)) * componentCount(a.type);
    if (elementSize == 0) fail(where + " has an unknown type or component type");
    if (a.bufferView >= 0 && a.count > 0) {  // without a bufferView the dense part is zeros
      const std::size_t view = static_cast<std::size_t>(a.bufferView);
      const std::uint64_t declared = strideOf(view, where);
      if (declared != 0 && declared < elementSize) {
        fail(where + ": byteStride " + std::to_string(declared) + " is smaller than an element (" +
             std::to_string(elementSize) + " bytes)");
      }
      const std::uint64_t stride = declared ? declared : elementSize;
      const unsigned char* base =
          viewBytes(a.bufferView, a.byteOffset, (a.count - 1) * stride + elementSize, where);
      for (std::size_t i = 0; i < a.count; ++i) fn(i, base + i * stride);
    }
    if (a.sparse.isSparse) {
      const auto n = static_cast<std::uint64_t>(std::max(a.sparse.count, 0));
      if (a.sparse.count <= 0 || n > a.count) {
        fail(where + ": sparse count " + std::to_string(a.sparse.count) + " must be in 1.." + std::to_string(a.count));
      }
      const int indexType = a.sparse.indices.componentType;
      if (indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          indexType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
        fail(where + ": sparse indices have component type " + std::to_string(indexType));
      }
      const std::uint64_t indexSize = static_cast<std::uint64_t>(componentSize(indexType));
      const unsigned char* indices = viewBytes(a.sparse.indices.bufferView,
                                               static_cast<std::uint64_t>(std::max(a.sparse.indices.byteOffset, 0)),
                                               n * indexSize, where + " sparse indices");
      const unsigned char* values = viewBytes(a.sparse.values.bufferView,
                                              static_cast<std::uint64_t>(std::max(a.sparse.values.byteOffset, 0)),
                                              n * elementSize, where + " sparse values");
      std::int64_t previous = -1;
      for (std::uint64_t k = 0; k < n; ++k) {
        const std::uint32_t target = readIndex(indices + k * indexSize, indexType);
        if (target >= a.count) {
          fail(where + ": sparse index " + std::to_string(k) + " is " + std::to_string(target) + ", past the " +
               std::to_string(a.count) + " elements of the accessor");
        }
        if (std::int64_t(target) <= previous) {
          fail(where + ": sparse indices must strictly increase (index " + std::to_string(k) + " is " +
               std::to_string(target) + ")");
        }
        previous = target;
        fn(target, values + k * elementSize);
      }
    }
  }

  const tinygltf::Model& model_;
  std::string file_;
  HostBudget& budget_;
};

}  // namespace sparsemorph::gltf
