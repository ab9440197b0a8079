#pragma once
// What the time step needs from a contact law. core/ knows only this interface;
// the law made of effects lives in contact/ (the floors run core <- contact).
#include <string>

#include "core/contact.hpp"

namespace sinterdem {

struct ContactTime {
    double seconds;     // duration of the shortest contact
    std::string cause;  // the parameter that sets it, e.g. "voigt_normal.stiffness = 2000 N/m"
};

class ContactModel {
  public:
    virtual ~ContactModel() = default;
    // Doubles of history kept per contact. History is zero at first touch and is
    // antisymmetric: when i and j swap roles, every entry changes sign.
    virtual int history_size() const = 0;
    virtual void apply(ContactBatch& batch, const StepContext& step) const = 0;
    // The shortest contact duration for a contact of effective mass m_eff.
    virtual ContactTime contact_time(double m_eff) const = 0;
    // How far apart (m, surface to surface) two bodies may be and still take
    // part in the law: the range of a term that acts across a gap (a liquid
    // bridge). 0: only touching contacts (overlap d > 0) reach the law. With a
    // reach, the batch also holds contacts with -reach < d <= 0, and every
    // effect must leave those alone unless it acts across the gap.
    virtual double reach() const { return 0; }
};

}  // namespace sinterdem
