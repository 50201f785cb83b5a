// The one door to glTF. Debian's libtinygltf ships the implementation (and
// stb_image) compiled in libtinygltf.so, so this file only includes the
// declarations: defining TINYGLTF_IMPLEMENTATION here would duplicate it.
#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <limits>

#include "sunlapse/error.h"
#include "sunlapse/gltf.h"
#include "sunlapse/spec.h"  // fnv1a64_hex

namespace sunlapse {

namespace fs = std::filesystem;

namespace {

// Keeps the texture bytes undecoded when only cameras and bounds are wanted.
bool skip_image_decoding(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                         const unsigned char*, int, void*) {
    return true;
}

glm::dmat4 local_matrix(const tinygltf::Node& node) {
    if (node.matrix.size() == 16)
        return glm::make_mat4(node.matrix.data());  // column-major, as glm
    glm::dmat4 m(1.0);
    if (node.translation.size() == 3)
        m = glm::translate(
            m, glm::dvec3(node.translation[0], node.translation[1], node.translation[2]));
    if (node.rotation.size() == 4) {
        // glTF stores quaternions as x, y, z, w; glm's constructor takes w first.
        const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
        m = m * glm::mat4_cast(q);
    }
    if (node.scale.size() == 3)
        m = glm::scale(m, glm::dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return m;
}

class ModelReader {
  public:
    ModelReader(const tinygltf::Model& model, const fs::path& path) : model_(model), path_(path) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw Error(path_.string() + ": " + what);
    }

    // Reads an accessor as `components` floats per element, undoing the
    // normalisation of integer types (KHR_mesh_quantization-style UVs).
    std::vector<float> floats(int accessor_index, int components, const std::string& what) const {
        const tinygltf::Accessor& a = accessor(accessor_index, what);
        if (tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type)) != components)
            fail(what + ": expected " + std::to_string(components) + " components per element");
        const auto [base, stride] = element_bytes(a, what);  // before sizing anything by count
        std::vector<float> out(a.count * components);
        for (std::size_t i = 0; i < a.count; ++i) {
            const unsigned char* e = base + i * stride;
            for (int c = 0; c < components; ++c) out[i * components + c] = component(a, e, c, what);
        }
        return out;
    }

    std::vector<unsigned> indices(int accessor_index, const std::string& what) const {
        const tinygltf::Accessor& a = accessor(accessor_index, what);
        if (a.type != TINYGLTF_TYPE_SCALAR) fail(what + ": indices must be scalars");
        const auto [base, stride] = element_bytes(a, what);
        std::vector<unsigned> out(a.count);
        for (std::size_t i = 0; i < a.count; ++i) {
            const unsigned char* e = base + i * stride;
            switch (a.componentType) {
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                    out[i] = *e;
                    break;
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                    uint16_t v;
                    std::memcpy(&v, e, 2);
                    out[i] = v;
                    break;
                }
                case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                    uint32_t v;
                    std::memcpy(&v, e, 4);
                    out[i] = v;
                    break;
                }
                default:
                    fail(what + ": indices must be unsigned byte, short or int");
            }
        }
        return out;
    }

    const tinygltf::Accessor& accessor(int index, const std::string& what) const {
        if (index < 0 || index >= int(model_.accessors.size())) fail(what + ": no such accessor");
        const tinygltf::Accessor& a = model_.accessors[index];
        if (a.sparse.isSparse) fail(what + ": sparse accessors are not supported");
        return a;
    }

  private:
    std::pair<const unsigned char*, std::size_t> element_bytes(const tinygltf::Accessor& a,
                                                               const std::string& what) const {
        if (a.bufferView < 0 || a.bufferView >= int(model_.bufferViews.size()))
            fail(what + ": accessor without a buffer view");
        const tinygltf::BufferView& view = model_.bufferViews[a.bufferView];
        if (view.buffer < 0 || view.buffer >= int(model_.buffers.size()))
            fail(what + ": buffer view without a buffer");
        const tinygltf::Buffer& buffer = model_.buffers[view.buffer];
        const int stride = a.ByteStride(view);
        if (stride <= 0) fail(what + ": invalid byte stride");
        const int component_size =
            tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
        const int component_count = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
        if (component_size <= 0 || component_count <= 0)
            fail(what + ": unsupported component type " + std::to_string(a.componentType) +
                 " or type " + std::to_string(a.type));
        const std::size_t element_size = std::size_t(component_size) * component_count;
        // Every bound below is a subtraction of a smaller from a larger size,
        // so a file's byte offsets and counts, however large, cannot wrap
        // them: an element count that would is refused, not allocated.
        const std::size_t size = buffer.data.size();
        if (view.byteOffset > size) fail(what + ": accessor runs past the end of its buffer");
        const std::size_t view_size = std::min(view.byteLength, size - view.byteOffset);
        const bool fits =
            a.byteOffset <= view_size &&
            (a.count == 0 || (element_size <= view_size - a.byteOffset &&
                              a.count - 1 <= (view_size - a.byteOffset - element_size) / stride));
        if (!fits) fail(what + ": accessor runs past the end of its buffer");
        return {buffer.data.data() + view.byteOffset + a.byteOffset, std::size_t(stride)};
    }

    float component(const tinygltf::Accessor& a, const unsigned char* element, int c,
                    const std::string& what) const {
        switch (a.componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float v;
                std::memcpy(&v, element + 4 * c, 4);
                return v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
                const float v = element[c];
                return a.normalized ? v / 255.0f : v;
            }
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const float v = static_cast<signed char>(element[c]);
                return a.normalized ? std::max(v / 127.0f, -1.0f) : v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                uint16_t v;
                std::memcpy(&v, element + 2 * c, 2);
                return a.normalized ? v / 65535.0f : float(v);
            }
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                int16_t v;
                std::memcpy(&v, element + 2 * c, 2);
                return a.normalized ? std::max(v / 32767.0f, -1.0f) : float(v);
            }
            default:
                fail(what + ": unsupported component type " + std::to_string(a.componentType));
        }
    }

    const tinygltf::Model& model_;
    fs::path path_;
};

// Triangle list from a primitive's mode; points and lines have no surface.
std::vector<unsigned> triangles(int mode, const std::vector<unsigned>& in) {
    std::vector<unsigned> out;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        out.assign(in.begin(), in.begin() + (in.size() / 3) * 3);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (std::size_t i = 2; i < in.size(); ++i) {
            // Every other triangle of a strip is wound the other way.
            if (i % 2 == 0)
                out.insert(out.end(), {in[i - 2], in[i - 1], in[i]});
            else
                out.insert(out.end(), {in[i - 1], in[i - 2], in[i]});
        }
    } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
        for (std::size_t i = 2; i < in.size(); ++i)
            out.insert(out.end(), {in[0], in[i - 1], in[i]});
    }
    return out;
}

Image decoded_texture(const tinygltf::Model& model, const tinygltf::Texture& texture) {
    if (texture.source < 0 || texture.source >= int(model.images.size()))
        return Image(1, 1, 4, 1.0f);  // a texture without an image samples as white
    const tinygltf::Image& im = model.images[texture.source];
    if (im.width <= 0 || im.height <= 0 || im.image.empty()) return Image(1, 1, 4, 1.0f);
    const int src_channels = im.component;
    const int channels = src_channels == 4 || src_channels == 2 ? 4 : 3;
    Image out(im.width, im.height, channels);
    const bool sixteen = im.bits == 16;
    const float scale = sixteen ? 1.0f / 65535.0f : 1.0f / 255.0f;
    auto value = [&](std::size_t i) {
        if (sixteen) {
            uint16_t v;
            std::memcpy(&v, im.image.data() + 2 * i, 2);
            return v * scale;
        }
        return im.image[i] * scale;
    };
    const std::size_t needed = std::size_t(im.width) * im.height * src_channels * (sixteen ? 2 : 1);
    if (im.image.size() < needed || src_channels < 1 || src_channels > 4)
        return Image(1, 1, 4, 1.0f);
    for (std::size_t p = 0; p < out.pixel_count(); ++p) {
        const std::size_t s = p * src_channels;
        float rgba[4] = {1, 1, 1, 1};
        if (src_channels <= 2) {
            rgba[0] = rgba[1] = rgba[2] = value(s);
            if (src_channels == 2) rgba[3] = value(s + 1);
        } else {
            for (int c = 0; c < src_channels; ++c) rgba[c] = value(s + c);
        }
        for (int c = 0; c < channels; ++c) out.pixels[p * channels + c] = rgba[c];
    }
    return out;
}

void grow_bounds(GltfScene& scene, bool& empty, const glm::vec3& p) {
    if (empty) {
        scene.bounds_min = scene.bounds_max = p;
        empty = false;
    } else {
        scene.bounds_min = glm::min(scene.bounds_min, p);
        scene.bounds_max = glm::max(scene.bounds_max, p);
    }
}

void add_primitive(const ModelReader& reader, const tinygltf::Primitive& prim,
                   const glm::dmat4& world, const std::string& node_name, const std::string& what,
                   GltfScene& scene) {
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN)
        return;
    const auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end()) return;
    GltfMesh mesh;
    mesh.name = node_name;
    mesh.material = prim.material;
    const std::vector<float> p = reader.floats(position->second, 3, what + " POSITION");
    const std::size_t n = p.size() / 3;
    std::vector<unsigned> raw;
    if (prim.indices >= 0) {
        raw = reader.indices(prim.indices, what + " indices");
        for (unsigned i : raw)
            if (i >= n)
                reader.fail(what + ": index " + std::to_string(i) + " past the vertex count");
    } else {
        raw.resize(n);
        for (std::size_t i = 0; i < n; ++i) raw[i] = unsigned(i);
    }
    mesh.indices = triangles(prim.mode, raw);
    // A mirroring transform turns counter-clockwise into clockwise; swap two
    // corners so front faces stay counter-clockwise in world space.
    const glm::dmat3 linear(world);
    if (glm::determinant(linear) < 0)
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
            std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);

    mesh.positions.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        mesh.positions[i] =
            glm::vec3(world * glm::dvec4(p[3 * i], p[3 * i + 1], p[3 * i + 2], 1.0));

    const auto normal = prim.attributes.find("NORMAL");
    mesh.normals.assign(n, glm::vec3(0.0f));
    if (normal != prim.attributes.end()) {
        const std::vector<float> nn = reader.floats(normal->second, 3, what + " NORMAL");
        if (nn.size() != p.size()) reader.fail(what + ": NORMAL and POSITION counts differ");
        // Normals transform by the inverse transpose, so non-uniform scale keeps them
        // perpendicular.
        const glm::dmat3 normal_matrix = glm::inverseTranspose(linear);
        for (std::size_t i = 0; i < n; ++i)
            mesh.normals[i] =
                glm::vec3(normal_matrix * glm::dvec3(nn[3 * i], nn[3 * i + 1], nn[3 * i + 2]));
    } else {
        // No normals: area-weighted face normals, as glTF asks for flat shading.
        for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            const unsigned a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
            const glm::vec3 face = glm::cross(mesh.positions[b] - mesh.positions[a],
                                              mesh.positions[c] - mesh.positions[a]);
            mesh.normals[a] += face;
            mesh.normals[b] += face;
            mesh.normals[c] += face;
        }
    }
    for (glm::vec3& v : mesh.normals) {
        const float length = glm::length(v);
        v = length > 0 ? v / length : glm::vec3(0, 1, 0);
    }
    for (const auto& [attribute, target] :
         {std::pair{"TEXCOORD_0", &mesh.uv0}, std::pair{"TEXCOORD_1", &mesh.uv1}}) {
        const auto uv = prim.attributes.find(attribute);
        if (uv == prim.attributes.end()) continue;
        const std::vector<float> t = reader.floats(uv->second, 2, what + " " + attribute);
        if (t.size() / 2 != n) reader.fail(what + ": " + attribute + " and POSITION counts differ");
        target->resize(n);
        for (std::size_t i = 0; i < n; ++i) (*target)[i] = glm::vec2(t[2 * i], t[2 * i + 1]);
    }
    scene.meshes.push_back(std::move(mesh));
}

// Bounds of a primitive from the accessor's min/max, without reading vertices.
void bounds_from_accessor(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                          const glm::dmat4& world, GltfScene& scene, bool& empty) {
    const auto position = prim.attributes.find("POSITION");
    if (position == prim.attributes.end() || position->second < 0 ||
        position->second >= int(model.accessors.size()))
        return;
    const tinygltf::Accessor& a = model.accessors[position->second];
    if (a.minValues.size() != 3 || a.maxValues.size() != 3) return;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 local((corner & 1) ? a.maxValues[0] : a.minValues[0],
                               (corner & 2) ? a.maxValues[1] : a.minValues[1],
                               (corner & 4) ? a.maxValues[2] : a.minValues[2]);
        grow_bounds(scene, empty, glm::vec3(world * glm::dvec4(local, 1.0)));
    }
}

}  // namespace

const GltfCamera* GltfScene::find_camera(const std::string& name) const {
    for (const GltfCamera& c : cameras)
        if (c.name == name) return &c;
    return nullptr;
}

GltfScene load_gltf(const fs::path& path, bool geometry) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw Error(path.string() + ": no such glTF file");
    tinygltf::TinyGLTF loader;
    if (!geometry) loader.SetImageLoader(&skip_image_decoding, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    // The file is read once: its bytes are parsed from memory and hashed.
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open the glTF file");
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.empty()) throw Error(path.string() + ": empty file, not a glTF file");
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (!binary) {
        // A .gltf is JSON: its first character past white space opens an object.
        const auto first = std::find_if_not(bytes.begin(), bytes.end(), [](char c) {
            return std::isspace(static_cast<unsigned char>(c));
        });
        if (first == bytes.end() || *first != '{')
            throw Error(path.string() +
                        ": not a glTF file (neither binary glTF, which starts with \"glTF\", "
                        "nor glTF JSON)");
    }
    if (bytes.size() > std::numeric_limits<unsigned int>::max())
        throw Error(path.string() + ": " + std::to_string(bytes.size()) +
                    " bytes, more than a glTF loader reads");
    // Images and .bin buffers are looked up beside the file, as the loader's
    // own file functions do.
    const std::string base_dir = path.parent_path().string();
    const auto length = static_cast<unsigned int>(bytes.size());
    const bool ok =
        binary ? loader.LoadBinaryFromMemory(&model, &err, &warn,
                                             reinterpret_cast<const unsigned char*>(bytes.data()),
                                             length, base_dir)
               : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), length, base_dir);
    if (!ok) {
        std::string message = err.empty() ? "unknown error" : err;
        std::replace(message.begin(), message.end(), '\n', ' ');
        while (!message.empty() && message.back() == ' ') message.pop_back();
        throw Error(path.string() + ": not a readable glTF file: " + message);
    }

    GltfScene scene;
    scene.file_hash = fnv1a64_hex(bytes.data(), bytes.size());
    const ModelReader reader(model, path);
    if (geometry) {
        for (const tinygltf::Material& m : model.materials) {
            GltfMaterial mat;
            mat.name = m.name;
            const auto& pbr = m.pbrMetallicRoughness;
            if (pbr.baseColorFactor.size() == 4)
                mat.base_color = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1],
                                           pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
            mat.base_color_texture = pbr.baseColorTexture.index;
            if (mat.base_color_texture >= int(model.textures.size())) mat.base_color_texture = -1;
            // glTF's texCoord: which TEXCOORD_n the texture is sampled with.
            // Only the two sets the meshes keep can be honoured; another would
            // paint the texture with the wrong UVs.
            mat.base_color_texcoord = pbr.baseColorTexture.texCoord;
            if (mat.base_color_texture >= 0 && mat.base_color_texcoord != 0 &&
                mat.base_color_texcoord != 1)
                reader.fail("material '" + m.name +
                            "': its base colour texture is sampled with "
                            "TEXCOORD_" +
                            std::to_string(mat.base_color_texcoord) +
                            ", and only TEXCOORD_0 and TEXCOORD_1 are read");
            mat.roughness = float(pbr.roughnessFactor);
            mat.metallic = float(pbr.metallicFactor);
            scene.materials.push_back(mat);
        }
        for (const tinygltf::Texture& t : model.textures)
            scene.textures.push_back(decoded_texture(model, t));
    }

    // Roots: the default scene's, else the first scene's, else every node no
    // one points at as a child.
    std::vector<int> roots;
    if (!model.scenes.empty()) {
        const int s = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size())
                          ? model.defaultScene
                          : 0;
        roots = model.scenes[s].nodes;
    } else {
        std::vector<bool> is_child(model.nodes.size(), false);
        for (const auto& node : model.nodes)
            for (int c : node.children)
                if (c >= 0 && c < int(is_child.size())) is_child[c] = true;
        for (int i = 0; i < int(model.nodes.size()); ++i)
            if (!is_child[i]) roots.push_back(i);
    }

    bool empty_bounds = true;
    std::vector<int> depth_guard(model.nodes.size(), 0);
    struct Pending {
        int node;
        glm::dmat4 parent_world;
        std::string parent_name;
    };
    std::vector<Pending> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it)
        stack.push_back({*it, glm::dmat4(1.0), ""});
    while (!stack.empty()) {
        const Pending item = stack.back();
        stack.pop_back();
        if (item.node < 0 || item.node >= int(model.nodes.size()))
            reader.fail("node index " + std::to_string(item.node) + " out of range");
        // glTF forbids cycles; a broken file must not loop forever.
        if (++depth_guard[item.node] > 1)
            reader.fail("node " + std::to_string(item.node) +
                        " is reached twice (cycle or shared node)");
        const tinygltf::Node& node = model.nodes[item.node];
        const glm::dmat4 world = item.parent_world * local_matrix(node);
        const std::string name = node.name.empty() ? item.parent_name : node.name;

        if (node.camera >= 0 && node.camera < int(model.cameras.size())) {
            const tinygltf::Camera& cam = model.cameras[node.camera];
            GltfCamera c;
            // Unnamed camera nodes (exporters' orientation helpers) take their parent's name.
            c.name = !node.name.empty()          ? node.name
                     : !item.parent_name.empty() ? item.parent_name
                                                 : cam.name;
            c.named_by_parent = node.name.empty() && !item.parent_name.empty();
            c.perspective = cam.type == "perspective" && cam.perspective.yfov > 0;
            if (c.perspective) c.yfov_radians = float(cam.perspective.yfov);
            c.world = glm::mat4(world);
            scene.cameras.push_back(c);
        }
        if (node.mesh >= 0 && node.mesh < int(model.meshes.size())) {
            const tinygltf::Mesh& mesh = model.meshes[node.mesh];
            for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
                const std::string what = (mesh.name.empty() ? "mesh " + std::to_string(node.mesh)
                                                            : "mesh \"" + mesh.name + "\"") +
                                         " primitive " + std::to_string(p);
                if (geometry) {
                    add_primitive(reader, mesh.primitives[p], world,
                                  name.empty() ? mesh.name : name, what, scene);
                } else {
                    bounds_from_accessor(model, mesh.primitives[p], world, scene, empty_bounds);
                }
            }
        }
        for (auto c = node.children.rbegin(); c != node.children.rend(); ++c)
            stack.push_back({*c, world, name});
    }
    if (geometry)
        for (const GltfMesh& m : scene.meshes)
            for (const glm::vec3& p : m.positions) grow_bounds(scene, empty_bounds, p);
    return scene;
}

std::string file_hash(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path.string() + ": cannot open for hashing");
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return fnv1a64_hex(bytes.data(), bytes.size());
}

}  // namespace sunlapse
