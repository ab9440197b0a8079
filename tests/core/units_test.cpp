#include "core/units.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

using namespace sinterdem;

TEST(units, parses_common_quantities) {
    EXPECT_DOUBLE_EQ(parse_quantity("16 mm", dim::length, "d"), 0.016);
    EXPECT_DOUBLE_EQ(parse_quantity("12 mN", dim::force, "f"), 0.012);
    EXPECT_DOUBLE_EQ(parse_quantity("31.8 mm/s", dim::velocity, "v"), 0.0318);
    EXPECT_DOUBLE_EQ(parse_quantity("2500 kg/m^3", dim::density, "rho"), 2500.0);
    EXPECT_DOUBLE_EQ(parse_quantity("0.5 N s/m", dim::damping, "eta"), 0.5);
    EXPECT_DOUBLE_EQ(parse_quantity("9.81 m/s^2", dim::acceleration, "g"), 9.81);
    EXPECT_DOUBLE_EQ(parse_quantity("2 g/cm^3", dim::density, "rho"), 2000.0);
    EXPECT_NEAR(parse_quantity("180 deg", dim::none, "a"), 3.14159265358979, 1e-12);
}

TEST(units, bare_number_is_si) {
    EXPECT_DOUBLE_EQ(parse_quantity("2000", dim::none, "k"), 2000.0);
    auto q = parse_quantity("1e-5");
    EXPECT_DOUBLE_EQ(q.value, 1e-5);
    EXPECT_TRUE(q.dimension == dim::none);
}

TEST(units, wrong_dimension_names_value_and_units) {
    try {
        parse_quantity("16 mm/s", dim::length, "materials.feed.diameter");
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("materials.feed.diameter"), std::string::npos) << m;
        EXPECT_NE(m.find("m/s"), std::string::npos) << m;
    }
}

TEST(units, rejects_unknown_units_and_garbage) {
    EXPECT_THROW(parse_quantity("16 furlong"), InputError);
    EXPECT_THROW(parse_quantity("mm 16"), InputError);
    EXPECT_THROW(parse_quantity("16 mm/"), InputError);
    EXPECT_THROW(parse_quantity("16 m^x"), InputError);
    EXPECT_THROW(parse_quantity("nan"), InputError);
}
