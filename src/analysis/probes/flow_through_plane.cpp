// flow_through_plane: the mass that crossed a plane (along its normal, less what
// crossed back) since the last sample, and that mass per second.
// Keys: point (m), normal. A particle's side is remembered by its id.
#include <algorithm>
#include <sstream>
#include <unordered_map>

#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/error.hpp"
#include "core/serial.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class FlowThroughPlane : public Probe {
  public:
    explicit FlowThroughPlane(const TableReader& t)
        : point_(t.vector("point", dim::length)), normal_(t.vector("normal", dim::none)) {
        if (!(normal_.norm() > 0)) throw InputError(t.where("normal") + ": must not be zero");
        normal_.normalize();
    }
    std::string header() const override { return "mass_crossed_kg,mass_flow_kg_s"; }
    std::string row(const World& w) override {
        const auto& p = w.particles;
        double crossed = 0;
        std::unordered_map<std::uint32_t, std::int8_t> now;
        now.reserve(p.size());
        for (std::size_t i = 0; i < p.size(); ++i) {
            const std::int8_t s = (p.x[i] - point_).dot(normal_) > 0 ? 1 : -1;
            const auto id = p.cold.id[i];
            now[id] = s;
            auto it = side_.find(id);
            if (it != side_.end() && it->second != s) crossed += s * p.mass(i);
        }
        side_.swap(now);
        const double interval = w.time - last_time_;
        last_time_ = w.time;
        std::ostringstream out;
        out.precision(9);
        out << crossed << "," << (interval > 0 ? crossed / interval : 0.0);
        return out.str();
    }
    std::string save_state() const override {
        std::vector<std::uint32_t> ids;
        std::vector<std::int8_t> sides;
        for (const auto& [id, s] : side_) ids.push_back(id);
        std::sort(ids.begin(), ids.end());
        for (auto id : ids) sides.push_back(side_.at(id));
        ByteWriter b;
        b.vec(ids);
        b.vec(sides);
        b.pod(last_time_);
        return b.bytes();
    }
    void load_state(const std::string& bytes) override {
        ByteReader r(bytes, "checkpoint: flow_through_plane probe");
        const auto ids = r.vec<std::uint32_t>();
        const auto sides = r.vec<std::int8_t>();
        if (ids.size() != sides.size()) r.fail("ids and sides differ in length");
        last_time_ = r.pod<double>();
        side_.clear();
        for (std::size_t k = 0; k < ids.size(); ++k) side_[ids[k]] = sides[k];
    }

  private:
    Vec3 point_, normal_;
    std::unordered_map<std::uint32_t, std::int8_t> side_;
    double last_time_ = 0;
};

}  // namespace

ProbeInfo flow_through_plane_info() {
    return {"flow_through_plane", "mass crossing a plane (point, normal) per interval",
            [](const TableReader& t) { return std::make_unique<FlowThroughPlane>(t); }};
}

}  // namespace sinterdem
