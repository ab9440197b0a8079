// Candidate triangles from Embree 3: a BVH over the mesh and rtcPointQuery with
// the query radius; the callback keeps triangles that are truly within range.
#include <embree3/rtcore.h>

#include <algorithm>
#include <stdexcept>

#include "mesh/candidate_search.hpp"

namespace sinterdem {
namespace {

struct QueryData {
    const TriangleMesh* mesh;
    Vec3 x;
    double range;
    std::vector<SearchHit>* out;
};

bool collect(RTCPointQueryFunctionArguments* args) {
    auto* q = static_cast<QueryData*>(args->userPtr);
    ClosestPoint c{};
    if (within(*q->mesh, args->primID, q->x, q->range, &c)) q->out->push_back({args->primID, c});
    return false;  // the query radius is not shrunk: we want all of them
}

class EmbreeSearch : public CandidateSearch {
  public:
    explicit EmbreeSearch(const TriangleMesh& m) : mesh_(m) {
        device_ = rtcNewDevice(nullptr);
        if (!device_) throw std::runtime_error("Embree: cannot create a device");
        scene_ = rtcNewScene(device_);
        RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                              RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                              m.vertices.size()));
        // Embree's BVH is in single precision: each box is widened by the
        // rounding so no triangle within range is missed; `within` is exact.
        for (std::size_t k = 0; k < m.vertices.size(); ++k)
            for (int a = 0; a < 3; ++a)
                v[3 * k + static_cast<std::size_t>(a)] = static_cast<float>(m.vertices[k][a]);
        auto* idx = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                    3 * sizeof(unsigned), m.triangles.size()));
        for (std::size_t t = 0; t < m.triangles.size(); ++t)
            for (int a = 0; a < 3; ++a)
                idx[3 * t + static_cast<std::size_t>(a)] =
                    m.triangles[t][static_cast<std::size_t>(a)];
        rtcCommitGeometry(geom);
        rtcAttachGeometry(scene_, geom);
        rtcReleaseGeometry(geom);
        rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
        rtcCommitScene(scene_);
        slack_ = 1e-6 * std::max(1.0, m.bounding_diagonal());
    }
    ~EmbreeSearch() override {
        rtcReleaseScene(scene_);
        rtcReleaseDevice(device_);
    }
    EmbreeSearch(const EmbreeSearch&) = delete;
    EmbreeSearch& operator=(const EmbreeSearch&) = delete;

    void query_hits(const Vec3& x, double range, std::vector<SearchHit>& out) const override {
        const std::size_t first = out.size();
        QueryData data{&mesh_, x, range, &out};
        RTCPointQuery q;
        q.x = static_cast<float>(x.x());
        q.y = static_cast<float>(x.y());
        q.z = static_cast<float>(x.z());
        q.radius = static_cast<float>(range + slack_);
        q.time = 0.f;
        RTCPointQueryContext context;
        rtcInitPointQueryContext(&context);
        rtcPointQuery(scene_, &q, &context, collect, &data);
        const auto by_triangle = [](const SearchHit& a, const SearchHit& b) {
            return a.triangle < b.triangle;
        };
        const auto same = [](const SearchHit& a, const SearchHit& b) {
            return a.triangle == b.triangle;
        };
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), by_triangle);
        out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(), same),
                  out.end());
    }

  private:
    const TriangleMesh& mesh_;
    RTCDevice device_;
    RTCScene scene_;
    double slack_;
};

}  // namespace

std::unique_ptr<CandidateSearch> make_embree_search(const TriangleMesh& mesh) {
    return std::make_unique<EmbreeSearch>(mesh);
}

}  // namespace sinterdem
