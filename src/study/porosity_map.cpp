#include "study/porosity_map.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.hpp"

namespace sinterdem {

PorosityMap read_porosity_map(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open the porosity map");
    std::string line;
    std::getline(in, line);
    if (line.rfind("time_s,i,j,k,x_m,y_m,z_m,porosity", 0) != 0)
        throw InputError(path + ":1: not a porosity probe's file");
    struct Row {
        double t;
        CellIndex c;
        Vec3 x;
        double e;
    };
    std::vector<Row> rows;
    int number = 1;
    while (std::getline(in, line)) {
        ++number;
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream s(line);
        Row r{};
        std::string e;
        if (!(s >> r.t >> r.c[0] >> r.c[1] >> r.c[2] >> r.x.x() >> r.x.y() >> r.x.z() >> e))
            throw InputError(path + ":" + std::to_string(number) + ": cannot read the row");
        r.e = e == "nan" ? NAN : std::stod(e);
        rows.push_back(r);
    }
    if (rows.empty()) throw InputError(path + ": no sample");
    PorosityMap m;
    m.time = rows.back().t;
    std::vector<Row> last;
    for (const auto& r : rows)
        if (r.t == m.time) last.push_back(r);
    for (const auto& r : last) {
        m.porosity[r.c] = r.e;
        for (int a = 0; a < 3; ++a) m.cells[a] = std::max(m.cells[a], r.c[a] + 1);
    }
    // The cell edge from two neighbouring centres along some axis.
    for (const auto& r : last)
        for (const auto& q : last)
            for (int a = 0; a < 3 && m.cell == 0; ++a)
                if (q.c[a] == r.c[a] + 1 && q.c[(a + 1) % 3] == r.c[(a + 1) % 3] &&
                    q.c[(a + 2) % 3] == r.c[(a + 2) % 3])
                    m.cell = q.x[a] - r.x[a];
    if (!(m.cell > 0)) throw InputError(path + ": the map needs two cells along some axis");
    const Row& r0 = last.front();
    m.origin = r0.x - m.cell * Vec3(r0.c[0] + 0.5, r0.c[1] + 0.5, r0.c[2] + 0.5);
    return m;
}

BarRegions bar_regions(const PorosityMap& map, const std::vector<std::array<Vec3, 2>>& bars,
                       int along, int up) {
    const int beside = 3 - along - up;
    // Cell index range [first, last] that an interval [lo, hi] overlaps on axis a.
    auto span = [&](double lo, double hi, int a) {
        const double o = map.origin[a];
        int first = static_cast<int>(std::floor((lo - o) / map.cell));
        int last = static_cast<int>(std::ceil((hi - o) / map.cell)) - 1;
        return std::array<int, 2>{std::max(first, 0), std::min(last, map.cells[a] - 1)};
    };
    std::set<CellIndex> bar, below, above, side, length;
    for (const auto& [lo, hi] : bars) {
        // Along the bar: cells whose centre lies within its length.
        const double o = map.origin[along];
        for (int n = 0; n < map.cells[along]; ++n) {
            const double centre = o + (n + 0.5) * map.cell;
            if (centre < lo[along] || centre > hi[along]) continue;
            const auto rows = span(lo[up], hi[up], up);
            const auto cols = span(lo[beside], hi[beside], beside);
            auto cell = [&](int u, int b) {
                CellIndex c{};
                c[along] = n;
                c[up] = u;
                c[beside] = b;
                return c;
            };
            for (int u = 0; u < map.cells[up]; ++u)
                for (int b = 0; b < map.cells[beside]; ++b) length.insert(cell(u, b));
            for (int b = cols[0]; b <= cols[1]; ++b) {
                for (int u = rows[0]; u <= rows[1]; ++u) bar.insert(cell(u, b));
                if (rows[0] > 0) below.insert(cell(rows[0] - 1, b));
                if (rows[1] + 1 < map.cells[up]) above.insert(cell(rows[1] + 1, b));
            }
            for (int u = rows[0]; u <= rows[1]; ++u) {
                if (cols[0] > 0) side.insert(cell(u, cols[0] - 1));
                if (cols[1] + 1 < map.cells[beside]) side.insert(cell(u, cols[1] + 1));
            }
        }
    }
    BarRegions r;
    auto keep = [&](const std::set<CellIndex>& s, std::vector<CellIndex>& out) {
        for (const auto& c : s)
            if (!bar.count(c)) out.push_back(c);
    };
    r.bar.assign(bar.begin(), bar.end());
    keep(below, r.below);
    keep(above, r.above);
    keep(side, r.beside);
    r.length.assign(length.begin(), length.end());
    return r;
}

}  // namespace sinterdem
