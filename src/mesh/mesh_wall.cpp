#include "mesh/mesh_wall.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.hpp"
#include "core/serial.hpp"
#include "mesh/closest_point.hpp"

namespace sinterdem {

MeshWall::MeshWall(std::string name, TriangleMesh mesh, SearchBackend backend,
                   const RigidMotionSpec& motion, double merge_angle_deg)
    : name_(std::move(name)),
      mesh_(std::move(mesh)),
      motion_(motion),
      cos_merge_(std::cos(merge_angle_deg * std::numbers::pi / 180.0)) {
    require(!mesh_.triangles.empty(), "wall " + name_ + ": the mesh has no triangles");
    require(merge_angle_deg >= 0 && merge_angle_deg < 90,
            "wall " + name_ + ": merge_angle must be in [0, 90) degrees, got " +
                std::to_string(merge_angle_deg));
    if (mesh_.edges.empty()) mesh_.build_topology();
    search_ = make_search(mesh_, backend);
    box_lo_ = box_hi_ = mesh_.vertices.front();
    for (const auto& v : mesh_.vertices) {
        body_radius_ = std::max(body_radius_, v.norm());
        box_lo_ = box_lo_.cwiseMin(v);
        box_hi_ = box_hi_.cwiseMax(v);
    }
    flat_ = find_flat_regions(mesh_);
    face_.resize(mesh_.triangles.size());
    for (std::uint32_t t = 0; t < mesh_.triangles.size(); ++t) {
        const Vec3 n = mesh_.normal(t);  // zero for a degenerate triangle
        Face& f = face_[t];
        f.plane = {n, n.dot(mesh_.corner(t, 0))};
        for (std::size_t k = 0; k < 3; ++k) {
            const Vec3 from = mesh_.corner(t, static_cast<int>(k)),
                       to = mesh_.corner(t, static_cast<int>((k + 1) % 3));
            f.test.inward[k] = n.cross(to - from);  // towards the third corner
            f.test.offset[k] = f.test.inward[k].dot(from);
        }
    }
    note_pose();
}

void MeshWall::note_pose() {
    at_rest_pose_ =
        pose_.rotation == Eigen::Matrix3d::Identity() && pose_.translation == Vec3::Zero();
}

void MeshWall::bounds(Vec3& lo, Vec3& hi) const {
    if (at_rest_pose_) {  // the body frame is the world's: the box itself
        lo = box_lo_;
        hi = box_hi_;
        return;
    }
    // The box of the mesh box's corners where they are now, widened by a hair
    // for the rounding of the change of frame.
    lo = Vec3::Constant(HUGE_VAL);
    hi = Vec3::Constant(-HUGE_VAL);
    for (int k = 0; k < 8; ++k) {
        const Vec3 corner((k & 1 ? box_hi_ : box_lo_).x(), (k & 2 ? box_hi_ : box_lo_).y(),
                          (k & 4 ? box_hi_ : box_lo_).z());
        const Vec3 w = pose_.to_world(corner);
        lo = lo.cwiseMin(w);
        hi = hi.cwiseMax(w);
    }
    const double hair = 1e-9 * ((hi - lo).maxCoeff() + pose_.translation.norm()) + 1e-12;
    lo.array() -= hair;
    hi.array() += hair;
}

void MeshWall::candidates(const Vec3& x, double r, double skin,
                          std::vector<std::uint32_t>& out) const {
    const double range = r + skin;
    const Vec3 xb = pose_.to_body(x);
    // Most particles are far from most walls: a box test spares the BVH query.
    if (((xb - box_lo_).array() < -range).any() || ((xb - box_hi_).array() > range).any()) return;
    // Kept per thread: candidates() runs for every particle at every rebuild.
    thread_local std::vector<SearchHit> hits;
    hits.clear();
    search_->query_hits(xb, range, hits);
    if (hits.size() < 2) {
        for (const SearchHit& h : hits) out.push_back(h.triangle);
        return;
    }
    thread_local std::vector<Candidate> found;
    found.clear();
    for (const SearchHit& hit : hits) {
        const std::uint32_t t = hit.triangle;
        const ClosestPoint& c = hit.closest;
        const double d2 = (xb - c.point).squaredNorm();
        const Plane& plane = face_[t].plane;
        const double h = plane.normal.dot(xb) - plane.offset;
        found.push_back({d2, std::max(0.0, d2 - h * h), t, c.region == Region::face});
    }
    // Nearest first: the triangle under a sphere then comes first, and touches()
    // skips the rest of its plane before their closest points.
    std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) {
        return a.distance2 != b.distance2 ? a.distance2 < b.distance2 : a.triangle < b.triangle;
    });
    leave_out_unreachable_inner(found, r, skin);
    for (const Candidate& c : found) out.push_back(c.triangle);
}

// Within a flat patch, a sphere whose centre projects into the patch feels one
// face contact: that of the triangle under its centre, which touches() meets
// first (nearest first) and which makes it skip the rest of the patch. Until the
// next rebuild the centre moves less than skin / 2 against the wall, so the
// triangle under it is within skin / 2 of where it projects now. An inner
// triangle farther than that (the margin) is therefore never the one under the
// centre, and is skipped anyway while the centre stays inside the patch. It
// does when it projects inside the patch now and no triangle at the patch's edge
// is within the margin (all those are among the candidates, within r + skin,
// when skin <= 4 r). Such triangles are left out here; on a finely tessellated
// wall they are most of the candidates. On a wall that moves, the margin is the
// whole skin: moved_since_rebuild bounds the motion of its vertices, which is
// that of a nearby sphere's place in the wall's frame only up to the lever of
// the rotation.
void MeshWall::leave_out_unreachable_inner(std::vector<Candidate>& found, double r,
                                           double skin) const {
    if (!(skin <= 4 * r)) return;
    struct Patch {
        std::uint32_t region;
        bool centre_inside, edge_near;
    };
    constexpr std::size_t max_patches = 8;
    std::array<Patch, max_patches> patches;
    std::size_t n = 0;
    const RigidMotionSpec& m = motion_.spec();
    const bool fixed = m.velocity == Vec3::Zero() && m.angular_velocity == Vec3::Zero();
    const double margin = fixed ? 0.5 * skin * (1 + 1e-9) : skin, margin2 = margin * margin;
    auto patch_of = [&](std::uint32_t region) -> Patch* {
        for (std::size_t k = 0; k < n; ++k)
            if (patches[k].region == region) return &patches[k];
        if (n == max_patches) return nullptr;
        patches[n] = {region, false, false};
        return &patches[n++];
    };
    for (const Candidate& c : found) {
        const std::uint32_t region = flat_.region[c.triangle];
        if (region == FlatRegions::none) continue;
        Patch* p = patch_of(region);
        if (!p) return;  // too many patches around one sphere: keep them all
        p->centre_inside = p->centre_inside || c.centre_above;
        p->edge_near = p->edge_near || (!flat_.inner[c.triangle] && c.in_plane2 <= margin2);
    }
    auto unreachable = [&](const Candidate& c) {
        if (!flat_.inner[c.triangle] || c.in_plane2 <= margin2) return false;
        const Patch* p = patch_of(flat_.region[c.triangle]);
        return p->centre_inside && !p->edge_near;
    };
    found.erase(std::remove_if(found.begin(), found.end(), unreachable), found.end());
}

std::string MeshWall::save_state() const {
    ByteWriter w;
    w.pod(pose_.rotation);
    w.pod(pose_.translation);
    w.pod(pose_at_rebuild_.rotation);
    w.pod(pose_at_rebuild_.translation);
    w.pod(time_);
    w.pod(motion_.state());
    return w.bytes();
}

void MeshWall::load_state(const std::string& bytes) {
    ByteReader r(bytes, "checkpoint: wall " + name_);
    pose_.rotation = r.pod<Eigen::Matrix3d>();
    pose_.translation = r.pod<Vec3>();
    pose_at_rebuild_.rotation = r.pod<Eigen::Matrix3d>();
    pose_at_rebuild_.translation = r.pod<Vec3>();
    time_ = r.pod<double>();
    motion_.set_state(r.pod<RigidMotion::State>());
    if (!r.done()) r.fail("unexpected bytes");
    note_pose();
}

void MeshWall::advance(double t, double dt) {
    time_ = t;
    motion_.advance(pose_, t, dt);
    note_pose();
}

double MeshWall::moved_since_rebuild() const {
    // Bound on any vertex's displacement: translation plus rotation angle times reach.
    const Eigen::Matrix3d dr = pose_.rotation * pose_at_rebuild_.rotation.transpose();
    const double angle = Eigen::AngleAxisd(dr).angle();
    const Vec3 origin_now = pose_.translation, origin_then = pose_at_rebuild_.translation;
    return (origin_now - origin_then).norm() + angle * body_radius_;
}

void MeshWall::touches(const Vec3& x, double r, std::span<const std::uint32_t> candidates,
                       std::vector<WallTouch>& out) const {
    struct Raw {
        std::uint32_t feature;
        Region region;
        Vec3 point, normal;
        double overlap;
    };
    // Kept per thread, grown as a sphere needs (no allocation once warm): a
    // sphere in a finely tessellated bowl touches every facet within its
    // radius, tens or hundreds, and each one counts.
    thread_local std::vector<Raw> raw;
    thread_local std::vector<std::size_t> kept;
    raw.clear();
    std::size_t n = 0;
    const Vec3 xb = at_rest_pose_ ? x : pose_.to_body(x);
    const double tol = 1e-7 * r;
    // Planes in which the centre projects inside a triangle: that face contact
    // is the deepest of its plane, and any other triangle of the same plane (a
    // tessellated wall offers tens) could only add a contact on its edge or
    // corner, in that plane, which the merge below drops. They are skipped
    // before their corners are read.
    constexpr int max_planes = 4;
    std::array<const Plane*, max_planes> planes;
    int n_planes = 0;
    auto in_a_face_plane = [&](const Plane& p) {
        for (int k = 0; k < n_planes; ++k) {
            const Plane& q = *planes[static_cast<std::size_t>(k)];
            const double c = p.normal.dot(q.normal);
            if (std::abs(c) >= 1 - 1e-12 &&
                std::abs(p.offset - (c > 0 ? q.offset : -q.offset)) <= tol)
                return true;
        }
        return false;
    };
    for (const std::uint32_t t : candidates) {
        // Farther than r from the triangle's plane is farther than r from the
        // triangle: most candidates end here, without the closest point.
        const Plane& plane = face_[t].plane;
        const bool flat = plane.normal.x() != 0 || plane.normal.y() != 0 || plane.normal.z() != 0;
        const double height = plane.normal.dot(xb) - plane.offset;
        if (flat && (std::abs(height) >= r || (n_planes > 0 && in_a_face_plane(plane)))) continue;
        // Each feature once (an edge or a corner is shared by several triangles).
        auto add = [&](std::uint32_t feature, Region region, const Vec3& point, const Vec3& normal,
                       double overlap) {
            bool seen = false;
            for (std::size_t k = 0; k < n && !seen; ++k) seen = raw[k].feature == feature;
            if (seen) return;
            raw.push_back({feature, region, point, normal, overlap});
            ++n;
            if (region == Region::face && n_planes < max_planes && flat)
                planes[static_cast<std::size_t>(n_planes++)] = &plane;
        };
        if (flat && face_[t].test.inside(xb)) {
            // The closest point is the centre's projection, |height| along the normal.
            add(mesh_.face_feature(t), Region::face, xb - height * plane.normal,
                height >= 0 ? plane.normal : Vec3(-plane.normal), r - std::abs(height));
            continue;
        }
        const Vec3 v0 = mesh_.corner(t, 0), v1 = mesh_.corner(t, 1), v2 = mesh_.corner(t, 2);
        const ClosestPoint c = closest_point_on_triangle(xb, v0, v1, v2);
        const Vec3 d = xb - c.point;
        const double dist = d.norm();
        if (dist >= r) continue;
        std::uint32_t feature = mesh_.face_feature(t);
        if (c.region == Region::edge)
            feature =
                mesh_.edge_feature(mesh_.triangle_edges[t][static_cast<std::size_t>(c.index)]);
        else if (c.region == Region::vertex)
            feature = mesh_.vertex_feature(mesh_.triangles[t][static_cast<std::size_t>(c.index)]);
        add(feature, c.region, c.point, dist > 0 ? Vec3(d / dist) : plane.normal, r - dist);
    }
    // Deepest first; ties (a sphere over a shared edge) by region then feature id,
    // so the same feature wins on every step.
    // (By insertion: one or two contacts, where std::sort's setup cost more; the
    // order is total, features being distinct, so any sort gives the same.)
    auto before = [](const Raw& a, const Raw& b) {
        if (a.overlap != b.overlap) return a.overlap > b.overlap;
        if (a.region != b.region) return a.region < b.region;
        return a.feature < b.feature;
    };
    for (std::size_t k = 1; k < n; ++k)
        for (std::size_t q = k; q > 0 && before(raw[q], raw[q - 1]); --q)
            std::swap(raw[q], raw[q - 1]);
    kept.clear();
    for (std::size_t k = 0; k < n; ++k) {
        bool drop = false;
        for (std::size_t q = 0; q < kept.size() && !drop; ++q) {
            const Raw& deeper = raw[kept[q]];
            drop = (raw[k].point - deeper.point).dot(deeper.normal) <= tol ||
                   raw[k].normal.dot(deeper.normal) > cos_merge_;
        }
        if (!drop) kept.push_back(k);
    }
    for (std::size_t q = 0; q < kept.size(); ++q) {
        const Raw& c = raw[kept[q]];
        if (at_rest_pose_)
            out.push_back({c.feature, c.normal, c.overlap, c.point});
        else
            out.push_back(
                {c.feature, pose_.rotation * c.normal, c.overlap, pose_.to_world(c.point)});
    }
}

}  // namespace sinterdem
