// The LIGGGHTS forms of the tangential and rolling terms, against their closed
// forms on one batch of contacts (the effects' own arithmetic, so within 1e-12
// relative), beside sinterdem's defaults on the same contacts:
//  - tangential_spring, cap = "spring" (LIGGGHTS's `tangential history`): the
//    spring's force K_t xi is capped at mu N and the dashpot -eta v_t added
//    only while the contact sticks; the default caps the two together. A
//    contact whose spring is under the cap but whose dashpot takes the total
//    over it sticks in the first and slides in the second.
//  - rolling_friction, at_rest = "none", load = "elastic", limiter = "none",
//    direction = "whole_spin" (LIGGGHTS's cdt): M = -mu_r K_n d R* w / |w +
//    twist|, at full strength however slow the spin; the default has the
//    law's limit force K_n d + eta dd/dt, the direction of w alone, and stops
//    a slow spin within the step instead of reversing it.
// Eleven contacts each: a group of eight lanes and a tail of three.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr int n = 11;
constexpr double kn = 2e4, d = 1e-4, radius = 0.004, dt = 1e-5;

std::unique_ptr<ContactBatch> batch(int history_size) {
    return wall_contact_batch(n, history_size, d, radius);
}

}  // namespace

TEST(liggghts_forms, the_spring_alone_is_capped_and_the_dashpot_joins_a_sticking_contact) {
    const double kt = 1e4, eta = 0.5, mu = 0.5, cap = mu * kn * d;  // cap 1 N
    for (const char* form : {"spring", "total"}) {
        const auto l = law({{"voigt_normal", {{"stiffness", num(kn)}, {"damping", "0"}}},
                            {"tangential_spring",
                             {{"stiffness", num(kt)},
                              {"damping", num(eta)},
                              {"friction", num(mu)},
                              {"cap", form}}}});
        auto b = batch(3);
        for (int k = 0; k < n; ++k) {
            // Springs from 0.26 to 1.76 times the cap; the dashpot adds 0.8 of it,
            // the same way: contacts 0 to 4 part the two forms.
            b->history[0][k] = (0.1 + 0.15 * k) * cap / kt;
            b->history[1][k] = b->history[2][k] = 0;
            b->v_tangential.set(k, Vec3(0.8 * cap / eta, 0, 0));
        }
        const ContactBatch before = *b;
        b->clear_results();
        l->apply(*b, StepContext{dt});
        const bool spring_cap = std::string(form) == "spring";
        for (int k = 0; k < n; ++k) {
            const double v = before.v_tangential.at(k).x();
            const double xi = before.history[0][k] + v * dt;
            const double spring = -kt * xi, dash = -eta * v;
            const double capped = spring_cap ? spring : spring + dash;
            const bool slides = std::abs(capped) > cap;
            const double f = slides ? std::copysign(cap, capped) : spring + dash;
            const double held = slides ? -f / kt : xi;
            EXPECT_NEAR(b->force.at(k).x(), f, 1e-12 * cap) << form << ", contact " << k;
            EXPECT_NEAR(b->history[0][k], held, 1e-12 * cap / kt) << form << ", contact " << k;
            // The case the forms part on: spring under the cap, total over it.
            if (k <= 4) {
                ASSERT_LT(std::abs(spring), cap) << k;
                ASSERT_GT(std::abs(spring + dash), cap) << k;
                if (spring_cap)
                    EXPECT_GT(std::abs(b->force.at(k).x()), cap) << "sticks, dashpot added";
                else
                    EXPECT_NEAR(std::abs(b->force.at(k).x()), cap, 1e-12) << "slides";
            }
        }
    }
}

TEST(liggghts_forms, the_cdt_torque_is_the_springs_load_against_the_whole_spin_unlimited) {
    const double mu_r = 0.2, eta = 0.5, rate = 0.02;  // eta dd/dt = 0.01 N against K_n d = 2 N
    const double inertia = 1e-8;                      // 1 / inv_inertia_sum
    for (bool liggghts : {true, false}) {
        const ParamInput rolling =
            liggghts ? ParamInput{{"coefficient", num(mu_r)}, {"lever", "particle_radius"},
                                  {"at_rest", "none"},        {"load", "elastic"},
                                  {"limiter", "none"},        {"direction", "whole_spin"}}
                     : ParamInput{{"coefficient", num(mu_r)},
                                  {"lever", "particle_radius"},
                                  {"at_rest", "none"}};
        const auto l = law({{"voigt_normal", {{"stiffness", num(kn)}, {"damping", num(eta)}}},
                            {"rolling_friction", rolling}});
        auto b = batch(0);
        for (int k = 0; k < n; ++k) {
            // Rolling about x from 1e-6 to 1e4 rad/s, with a twist of half as much.
            const double w = std::pow(10.0, -6 + k);
            b->omega_relative.set(k, Vec3(w, 0, 0.5 * w));
            b->overlap_rate[k] = rate;
        }
        const ContactBatch before = *b;
        b->clear_results();
        l->apply(*b, StepContext{dt});
        for (int k = 0; k < n; ++k) {
            const Vec3 spin = before.omega_relative.at(k);
            const double w = spin.x();
            double m;  // the torque about x on i
            if (liggghts) {
                m = -mu_r * radius * kn * d * w / spin.norm();
            } else {
                const double m_max = mu_r * radius * (kn * d + eta * rate);
                const double stop = inertia / dt * w;  // the torque that stops w within dt
                m = -std::min(m_max, stop);
            }
            EXPECT_NEAR(b->torque_i.at(k).x(), m, 1e-12 * std::abs(m)) << liggghts << ", " << k;
            EXPECT_NEAR(b->torque_j.at(k).x(), -m, 1e-12 * std::abs(m)) << liggghts << ", " << k;
            EXPECT_NEAR(b->torque_i.at(k).z(), 0.0, 1e-15) << "no torque about the normal";
        }
    }
}

TEST(liggghts_forms, the_forms_that_need_no_spring_at_rest_refuse_one) {
    for (const char* key : {"limiter", "direction"}) {
        const std::string value = std::string(key) == "limiter" ? "none" : "whole_spin";
        EXPECT_THROW(law({{"voigt_normal", {{"stiffness", num(kn)}, {"damping", "0"}}},
                          {"rolling_friction",
                           {{"coefficient", "0.2"}, {"lever", "particle_radius"}, {key, value}}}}),
                     InputError)
            << key;
    }
}
