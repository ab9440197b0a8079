#include "contact/contact_law.hpp"

#include <algorithm>
#include <limits>

#include "contact/registry.hpp"
#include "core/error.hpp"

namespace sinterdem {

ContactLaw::ContactLaw(const std::vector<EffectConfig>& effects, LimitForce limit_force)
    : limit_force_(limit_force) {
    for (const auto& cfg : effects) {
        const EffectInfo& info = find_effect(cfg.name);
        for (const auto& e : effects_)
            require(e.name != cfg.name, "contact effect " + cfg.name + " is given twice");
        ParamValues values(info.params, cfg.params, "effect " + cfg.name);
        effects_.push_back({info.stage, info.name, info.make(values), 0});
    }
    std::stable_sort(effects_.begin(), effects_.end(),
                     [](const Entry& a, const Entry& b) { return a.stage < b.stage; });
    const auto normals = std::count_if(effects_.begin(), effects_.end(), [](const Entry& e) {
        return e.stage == EffectStage::normal;
    });
    require(normals == 1,
            "a contact law needs exactly one normal effect (e.g. voigt_normal), got " +
                std::to_string(normals));
    for (auto& e : effects_) {
        e.history_offset = history_size_;
        history_size_ += e.effect->history_size();
    }
    require(history_size_ <= ContactBatch::max_history,
            "the chosen contact effects keep " + std::to_string(history_size_) +
                " doubles of history per contact; at most " +
                std::to_string(ContactBatch::max_history) + " are supported");
}

void ContactLaw::apply(ContactBatch& batch, const StepContext& step) const {
    for (const auto& e : effects_) e.effect->apply(batch, {step, limit_force_, e.history_offset});
}

double ContactLaw::reach() const {
    double r = 0;
    for (const auto& e : effects_) r = std::max(r, e.effect->reach());
    return r;
}

ContactTime ContactLaw::contact_time(double m_eff) const {
    ContactTime best{std::numeric_limits<double>::infinity(), "no spring"};
    double kn = 0;
    for (const auto& e : effects_)
        if (auto k = e.effect->normal_stiffness()) kn = *k;
    for (const auto& e : effects_)
        if (auto t = e.effect->contact_time(m_eff, kn); t && t->seconds < best.seconds) best = *t;
    return best;
}

}  // namespace sinterdem
