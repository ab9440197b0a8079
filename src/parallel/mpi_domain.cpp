#include "parallel/mpi_domain.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <numeric>

#include "core/error.hpp"
#include "core/serial.hpp"
#include "core/vec3.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// A box with faces at +-infinity where no cut bounds it.
struct Box {
    Vec3 lo = Vec3::Constant(-inf), hi = Vec3::Constant(inf);
    double squared_distance(const Vec3& x) const { return box_distance2(x, lo, hi); }
};

// A node of the bisection tree: a leaf is a rank's box.
struct Node {
    int first_rank = 0, ranks = 1;
    int axis = 0;
    double cut = 0;
    int left = -1, right = -1;  // children, -1 for a leaf
    Box region;                 // the space the node owns
    Box extent;                 // its part of the particles' bounding box (for the histograms)
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int to_int(std::size_t n) {
    require(n <= static_cast<std::size_t>(std::numeric_limits<int>::max()),
            "MPI message over 2 GB: too many particles per rank");
    return static_cast<int>(n);
}

class MpiDomain final : public Decomposition {
  public:
    MpiDomain() {
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
        send_.resize(static_cast<std::size_t>(ranks_));
        recv_.resize(static_cast<std::size_t>(ranks_));
        tree_.push_back(Node{0, ranks_, 0, 0, -1, -1, Box{}, Box{}});
        leaf_of_rank_.assign(static_cast<std::size_t>(ranks_), 0);
    }

    int rank() const override { return rank_; }
    int ranks() const override { return ranks_; }

    bool any(bool local) override {
        int v = local ? 1 : 0, out = 0;
        MPI_Allreduce(&v, &out, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
        return out != 0;
    }
    double max(double local) override {
        double out = 0;
        MPI_Allreduce(&local, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
        return out;
    }
    double sum(double local) override {
        double out = 0;
        MPI_Allreduce(&local, &out, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        return out;
    }
    std::vector<double> gather_all(const std::vector<double>& local) override {
        int n = to_int(local.size());
        std::vector<int> counts(static_cast<std::size_t>(ranks_)), displs(counts.size(), 0);
        MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
        std::partial_sum(counts.begin(), counts.end() - 1, displs.begin() + 1);
        std::vector<double> out(static_cast<std::size_t>(displs.back() + counts.back()));
        MPI_Allgatherv(local.data(), n, MPI_DOUBLE, out.data(), counts.data(), displs.data(),
                       MPI_DOUBLE, MPI_COMM_WORLD);
        return out;
    }
    std::vector<std::string> gather_to_root(const std::string& local) override {
        int n = to_int(local.size());
        std::vector<int> counts(static_cast<std::size_t>(ranks_)), displs(counts.size(), 0);
        MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
        std::partial_sum(counts.begin(), counts.end() - 1, displs.begin() + 1);
        std::string all(rank_ == 0 ? static_cast<std::size_t>(displs.back() + counts.back()) : 0,
                        '\0');
        MPI_Gatherv(local.data(), n, MPI_BYTE, all.data(), counts.data(), displs.data(), MPI_BYTE,
                    0, MPI_COMM_WORLD);
        std::vector<std::string> out;
        if (rank_ == 0)
            for (std::size_t r = 0; r < counts.size(); ++r)
                out.push_back(all.substr(static_cast<std::size_t>(displs[r]),
                                         static_cast<std::size_t>(counts[r])));
        return out;
    }
    std::string broadcast(const std::string& from_root) override {
        std::uint64_t n = from_root.size();
        MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
        std::string out = rank_ == 0 ? from_root : std::string(n, '\0');
        MPI_Bcast(out.data(), to_int(n), MPI_BYTE, 0, MPI_COMM_WORLD);
        return out;
    }

    bool owns(const Vec3& x) const override { return owner(x) == rank_; }

    void exchange(World& w) override {
        const auto t0 = std::chrono::steady_clock::now();
        w.forget_foreign_history();
        w.drop_ghosts();
        balance(w, false);
        migrate(w);
        make_ghosts(w);
        ++counters_.exchanges;
        counters_.seconds_exchange += seconds_since(t0);
    }

    void permuted(const std::vector<std::uint32_t>& order) override {
        std::vector<std::uint32_t> new_index(order.size());
        for (std::size_t k = 0; k < order.size(); ++k)
            new_index[order[k]] = static_cast<std::uint32_t>(k);
        for (auto* lists : {&send_, &recv_})
            for (auto& list : *lists)
                for (auto& i : list) i = new_index[i];
    }

    void update_ghosts(World& w) override {
        const auto t0 = std::chrono::steady_clock::now();
        auto& p = w.particles;
        out_.clear();
        for (const auto& list : send_)
            for (std::uint32_t i : list)
                for (const Vec3* a : {&p.x[i], &p.v[i], &p.omega[i]})
                    out_.insert(out_.end(), a->data(), a->data() + 3);
        in_.resize(static_cast<std::size_t>(recv_displs_.back() + recv_counts_.back()));
        // Point to point with the ranks that share ghosts only: a rank has a few
        // neighbours whatever the rank count.
        requests_.clear();
        for (int r = 0; r < ranks_; ++r) {
            const auto k = static_cast<std::size_t>(r);
            if (recv_counts_[k] > 0)
                MPI_Irecv(in_.data() + recv_displs_[k], recv_counts_[k], MPI_DOUBLE, r, ghost_tag,
                          MPI_COMM_WORLD, &requests_.emplace_back());
        }
        for (int r = 0; r < ranks_; ++r) {
            const auto k = static_cast<std::size_t>(r);
            if (send_counts_[k] > 0)
                MPI_Isend(out_.data() + send_displs_[k], send_counts_[k], MPI_DOUBLE, r, ghost_tag,
                          MPI_COMM_WORLD, &requests_.emplace_back());
        }
        MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
        std::size_t at = 0;
        for (const auto& list : recv_)
            for (std::uint32_t i : list) {
                for (Vec3* a : {&p.x[i], &p.v[i], &p.omega[i]}) {
                    *a = Vec3(in_[at], in_[at + 1], in_[at + 2]);
                    at += 3;
                }
            }
        counters_.seconds_update += seconds_since(t0);
    }

    void keep_owned(World& w) override {
        balance(w, true);
        std::vector<char> flag(w.particles.size(), 0);
        for (std::size_t i = 0; i < flag.size(); ++i) flag[i] = !owns(w.particles.x[i]);
        w.remove_particles(flag);
    }

    const DomainCounters& counters() const { return counters_; }

  private:
    int owner(const Vec3& x) const {
        int k = 0;
        while (tree_[static_cast<std::size_t>(k)].left >= 0) {
            const Node& n = tree_[static_cast<std::size_t>(k)];
            k = x[n.axis] < n.cut ? n.left : n.right;
        }
        return tree_[static_cast<std::size_t>(k)].first_rank;
    }

    // The cuts, level by level: each node's owned particles are counted in bins
    // along its longest side (summed over the ranks unless every rank holds the
    // same particles, `replicated`), and the cut goes where the count divides
    // in proportion to the ranks on each side, interpolated within its bin.
    void balance(const World& w, bool replicated) {
        const auto& x = w.particles.x;
        const std::size_t n = w.owned_count();
        double box[6] = {inf, inf, inf, inf, inf, inf};  // lo, -hi
        for (std::size_t i = 0; i < n; ++i)
            for (int a = 0; a < 3; ++a) {
                box[a] = std::min(box[a], x[i][a]);
                box[3 + a] = std::min(box[3 + a], -x[i][a]);
            }
        if (!replicated) MPI_Allreduce(MPI_IN_PLACE, box, 6, MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
        Box bounds;
        for (int a = 0; a < 3; ++a) {
            bounds.lo[a] = std::isfinite(box[a]) ? box[a] : 0.0;
            bounds.hi[a] = std::isfinite(box[3 + a]) ? -box[3 + a] : 0.0;
        }
        tree_.assign(1, Node{0, ranks_, 0, 0, -1, -1, Box{}, bounds});
        std::vector<int> node_of(n, 0);  // of each owned particle, at the current level
        std::vector<int> level{0};
        constexpr std::size_t bins = 1024;
        while (!level.empty()) {
            std::vector<int> split;
            for (int k : level)
                if (tree_[static_cast<std::size_t>(k)].ranks > 1) split.push_back(k);
            if (split.empty()) break;
            std::vector<int> slot(tree_.size(), -1);
            for (std::size_t s = 0; s < split.size(); ++s) {
                Node& node = tree_[static_cast<std::size_t>(split[s])];
                const Vec3 size = node.extent.hi - node.extent.lo;
                size.maxCoeff(&node.axis);
                slot[static_cast<std::size_t>(split[s])] = static_cast<int>(s);
            }
            std::vector<double> hist(split.size() * bins, 0.0);
            auto bin_of = [&](const Node& node, double v) {
                const double lo = node.extent.lo[node.axis], hi = node.extent.hi[node.axis];
                if (!(hi > lo)) return std::size_t{0};
                const double b = std::floor((v - lo) / (hi - lo) * static_cast<double>(bins));
                return static_cast<std::size_t>(std::clamp(b, 0.0, static_cast<double>(bins - 1)));
            };
            for (std::size_t i = 0; i < n; ++i) {
                const int s = slot[static_cast<std::size_t>(node_of[i])];
                if (s < 0) continue;
                const Node& node = tree_[static_cast<std::size_t>(node_of[i])];
                hist[static_cast<std::size_t>(s) * bins + bin_of(node, x[i][node.axis])] += 1;
            }
            if (!replicated)
                MPI_Allreduce(MPI_IN_PLACE, hist.data(), to_int(hist.size()), MPI_DOUBLE, MPI_SUM,
                              MPI_COMM_WORLD);
            std::vector<int> next;
            for (std::size_t s = 0; s < split.size(); ++s) {
                const int k = split[s];
                const double* h = &hist[s * bins];
                const double total = std::accumulate(h, h + bins, 0.0);
                Node node = tree_[static_cast<std::size_t>(k)];
                const int left_ranks = node.ranks / 2;
                const double target = total * left_ranks / node.ranks;
                const double lo = node.extent.lo[node.axis], hi = node.extent.hi[node.axis];
                const double width = (hi - lo) / static_cast<double>(bins);
                double cut = 0.5 * (lo + hi);
                if (total > 0) {
                    double below = 0;
                    std::size_t b = 0;
                    while (b + 1 < bins && below + h[b] < target) below += h[b++];
                    const double frac =
                        h[b] > 0 ? std::clamp((target - below) / h[b], 0.0, 1.0) : 0.5;
                    cut = lo + (static_cast<double>(b) + frac) * width;
                }
                Node left = node, right = node;
                left.ranks = left_ranks;
                right.first_rank = node.first_rank + left_ranks;
                right.ranks = node.ranks - left_ranks;
                left.region.hi[node.axis] = right.region.lo[node.axis] = cut;
                left.extent.hi[node.axis] = right.extent.lo[node.axis] = cut;
                left.left = left.right = right.left = right.right = -1;
                node.cut = cut;
                node.left = static_cast<int>(tree_.size());
                node.right = node.left + 1;
                tree_[static_cast<std::size_t>(k)] = node;
                tree_.push_back(left);
                tree_.push_back(right);
                next.push_back(node.left);
                next.push_back(node.right);
            }
            for (std::size_t i = 0; i < n; ++i) {
                const Node& node = tree_[static_cast<std::size_t>(node_of[i])];
                if (node.left >= 0)
                    node_of[i] = x[i][node.axis] < node.cut ? node.left : node.right;
            }
            level.swap(next);
        }
        for (std::size_t k = 0; k < tree_.size(); ++k)
            if (tree_[k].left < 0)
                leaf_of_rank_[static_cast<std::size_t>(tree_[k].first_rank)] = static_cast<int>(k);
    }

    // Bytes to every rank and from every rank.
    std::vector<std::string> alltoall(const std::vector<std::string>& out) {
        std::vector<int> sc(static_cast<std::size_t>(ranks_)), rc(sc.size()), sd(sc.size(), 0),
            rd(sc.size(), 0);
        for (std::size_t r = 0; r < sc.size(); ++r) sc[r] = to_int(out[r].size());
        MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, MPI_COMM_WORLD);
        std::partial_sum(sc.begin(), sc.end() - 1, sd.begin() + 1);
        std::partial_sum(rc.begin(), rc.end() - 1, rd.begin() + 1);
        std::string send, recv(static_cast<std::size_t>(rd.back() + rc.back()), '\0');
        for (const auto& s : out) send += s;
        MPI_Alltoallv(send.data(), sc.data(), sd.data(), MPI_BYTE, recv.data(), rc.data(),
                      rd.data(), MPI_BYTE, MPI_COMM_WORLD);
        std::vector<std::string> in;
        for (std::size_t r = 0; r < rc.size(); ++r)
            in.push_back(
                recv.substr(static_cast<std::size_t>(rd[r]), static_cast<std::size_t>(rc[r])));
        return in;
    }

    // Owned particles outside this rank's box go to the rank of their box.
    void migrate(World& w) {
        std::vector<std::vector<std::uint32_t>> leaving(static_cast<std::size_t>(ranks_));
        std::vector<char> flag(w.particles.size(), 0);
        for (std::size_t i = 0; i < w.particles.size(); ++i) {
            const int r = owner(w.particles.x[i]);
            if (r == rank_) continue;
            leaving[static_cast<std::size_t>(r)].push_back(static_cast<std::uint32_t>(i));
            flag[i] = 1;
            ++counters_.migrated;
        }
        const auto in = alltoall(w.pack_particles(leaving, true));
        w.remove_particles(flag);
        for (int r = 0; r < ranks_; ++r)
            if (r != rank_)
                w.append_particles(in[static_cast<std::size_t>(r)], false,
                                   "particles from rank " + std::to_string(r));
    }

    // Copies of the owned particles within reach of another rank's box.
    void make_ghosts(World& w) {
        const auto& p = w.particles;
        double r_max = 0;
        for (double r : p.radius) r_max = std::max(r_max, r);
        const double reach = 2 * max(r_max) + w.contact_reach() + w.skin;
        const Box& mine =
            tree_[static_cast<std::size_t>(leaf_of_rank_[static_cast<std::size_t>(rank_)])].region;
        for (auto& list : send_) list.clear();
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec3& x = p.x[i];
            // Deep inside the own box: no other box is within reach.
            const double inside = std::min((x - mine.lo).minCoeff(), (mine.hi - x).minCoeff());
            if (inside > reach) continue;
            for (int r = 0; r < ranks_; ++r) {
                if (r == rank_) continue;
                const Box& b =
                    tree_[static_cast<std::size_t>(leaf_of_rank_[static_cast<std::size_t>(r)])]
                        .region;
                if (b.squared_distance(x) <= reach * reach)
                    send_[static_cast<std::size_t>(r)].push_back(static_cast<std::uint32_t>(i));
            }
        }
        const auto in = alltoall(w.pack_particles(send_, false));
        counters_.ghost_copies = 0;
        for (int r = 0; r < ranks_; ++r) {
            auto& list = recv_[static_cast<std::size_t>(r)];
            list.clear();
            if (r == rank_) continue;
            const std::size_t first = w.particles.size();
            w.append_particles(in[static_cast<std::size_t>(r)], true,
                               "ghosts from rank " + std::to_string(r));
            for (std::size_t i = first; i < w.particles.size(); ++i)
                list.push_back(static_cast<std::uint32_t>(i));
            counters_.ghost_copies += list.size();
        }
        // The per-step messages keep these sizes until the next rebuild.
        send_counts_.assign(static_cast<std::size_t>(ranks_), 0);
        recv_counts_ = send_displs_ = recv_displs_ = send_counts_;
        for (std::size_t r = 0; r < send_counts_.size(); ++r) {
            send_counts_[r] = to_int(9 * send_[r].size());
            recv_counts_[r] = to_int(9 * recv_[r].size());
        }
        std::partial_sum(send_counts_.begin(), send_counts_.end() - 1, send_displs_.begin() + 1);
        std::partial_sum(recv_counts_.begin(), recv_counts_.end() - 1, recv_displs_.begin() + 1);
        counters_.ghost_bytes_step =
            sizeof(double) * static_cast<std::size_t>(send_displs_.back() + send_counts_.back());
    }

    int rank_ = 0, ranks_ = 1;
    std::vector<Node> tree_;
    std::vector<int> leaf_of_rank_;
    std::vector<std::vector<std::uint32_t>> send_, recv_;  // local indices, per rank
    std::vector<int> send_counts_, recv_counts_, send_displs_, recv_displs_;
    std::vector<double> out_, in_;
    std::vector<MPI_Request> requests_;
    static constexpr int ghost_tag = 17;
    DomainCounters counters_;
};

bool launched_by_mpirun() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
        if (std::getenv(name)) return true;
    return false;
}

bool mpi_running() {
    int on = 0, off = 0;
    MPI_Initialized(&on);
    MPI_Finalized(&off);
    return on && !off;
}

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
    if (!launched_by_mpirun()) return;
    int provided = 0;
    // Only the main thread calls MPI; the thread teams (core/team.hpp) run between the calls.
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
}

MpiSession::~MpiSession() {
    if (mpi_running()) MPI_Finalize();
}

bool MpiSession::active() {
    if (!mpi_running()) return false;
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    return size > 1;
}

void MpiSession::abort(int code) {
    if (mpi_running()) MPI_Abort(MPI_COMM_WORLD, code);
    std::exit(code);
}

std::unique_ptr<Decomposition> make_mpi_decomposition() {
    if (!MpiSession::active()) return nullptr;
    return std::make_unique<MpiDomain>();
}

const DomainCounters& domain_counters(const Decomposition& d) {
    return dynamic_cast<const MpiDomain&>(d).counters();
}

Particles gather_particles(const World& w, Decomposition& d) {
    std::vector<std::uint32_t> own;
    for (std::size_t i = 0; i < w.particles.size(); ++i)
        if (!w.is_ghost(i)) own.push_back(static_cast<std::uint32_t>(i));
    ByteWriter out;
    w.particles.pick(own).write(out);
    Particles all;
    const auto parts = d.gather_to_root(out.bytes());
    for (std::size_t r = 0; r < parts.size(); ++r) {
        ByteReader in(parts[r], "particles of rank " + std::to_string(r));
        all.append(Particles::read(in));
    }
    std::vector<std::uint32_t> order(all.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(),
              [&](std::uint32_t a, std::uint32_t b) { return all.cold.id[a] < all.cold.id[b]; });
    all.permute(order);
    all.set_next_id(w.particles.next_id());
    return all;
}

}  // namespace sinterdem
