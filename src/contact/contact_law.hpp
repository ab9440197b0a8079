#pragma once
// A contact law: the chosen effects, run over each batch in stage order.
#include <memory>
#include <string>
#include <vector>

#include "contact/effect.hpp"

namespace sinterdem {

struct EffectConfig {
    std::string name;   // registry name
    ParamInput params;  // as written by the user
};

class ContactLaw : public ContactModel {
  public:
    // Throws InputError: unknown effect, bad parameter, no normal effect, an effect twice.
    ContactLaw(const std::vector<EffectConfig>& effects,
               LimitForce limit_force = LimitForce::repulsive);

    int history_size() const override { return history_size_; }
    void apply(ContactBatch& batch, const StepContext& step) const override;
    ContactTime contact_time(double m_eff) const override;
    double reach() const override;
    LimitForce limit_force() const { return limit_force_; }

  private:
    struct Entry {
        EffectStage stage;
        std::string name;
        std::unique_ptr<Effect> effect;
        int history_offset;
    };
    std::vector<Entry> effects_;
    LimitForce limit_force_;
    int history_size_ = 0;
};

}  // namespace sinterdem
