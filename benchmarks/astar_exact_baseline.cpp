// Baseline for benchmarks/bench_astar.py: the improved A*'s exact-F search (docs/spec.md §2,
// maapf_mj.planning.kernels.search_states) written plainly in C++, as a fast hand-written
// implementation would be: flat calloc'ed g / parent / closed arrays of 32 states per node
// (8 incoming directions x turn-violated x slope-violated; the direction-less start state has a
// slot of its own), a binary heap (std::priority_queue) with lazy deletion, the same exact
// dominance pruning, the spec's heuristic h = w_length * 3D distance to the goal, ties broken
// by (smaller f, larger g, smaller id).
//
// usage: astar_exact_baseline IN.bin ROWS COLS SR SC GR GC SPACING W1 W2 W3 W4 W5 S
//                             TV0 TV1 TV2 TV3 TV4 SLOPE_LO SLOPE_HI PRUNE REPEATS
// IN.bin: ROWS*COLS float64 heights, ROWS*COLS uint8 blocked, ROWS*COLS float64 f2 (unweighted).
// TVm: 1 if a heading change of m*45 degrees is a sharp turn; SLOPE_LO/HI in rad.
// Prints: cost expanded path_nodes best_seconds peak_rss_kib
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <queue>
#include <vector>

struct Entry {
    double f, g;
    long id;
    bool operator<(const Entry& o) const {  // priority_queue pops the largest: invert
        if (f != o.f) return f > o.f;
        if (g != o.g) return g < o.g;
        return id > o.id;
    }
};

static const int DR[8] = {0, 1, 1, 1, 0, -1, -1, -1};
static const int DC[8] = {1, 1, 0, -1, -1, -1, 0, 1};
static const int K = 32;  // states per node: direction (8) x turn flag x slope flag

// The process's peak resident memory (VmHWM, KiB); ru_maxrss would include the parent's at fork.
static long peak_kib() {
    FILE* fh = std::fopen("/proc/self/status", "r");
    char line[256];
    long kib = -1;
    while (fh && std::fgets(line, sizeof line, fh))
        if (std::strncmp(line, "VmHWM:", 6) == 0) kib = std::atol(line + 6);
    if (fh) std::fclose(fh);
    return kib;
}

int main(int argc, char** argv) {
    if (argc != 24) {
        std::fprintf(stderr, "usage: %s IN.bin ROWS COLS SR SC GR GC SPACING W1 W2 W3 W4 W5 S "
                             "TV0..TV4 SLOPE_LO SLOPE_HI PRUNE REPEATS\n", argv[0]);
        return 2;
    }
    const long rows = std::atol(argv[2]), cols = std::atol(argv[3]);
    const long sr = std::atol(argv[4]), sc = std::atol(argv[5]);
    const long gr = std::atol(argv[6]), gc = std::atol(argv[7]);
    const double spacing = std::atof(argv[8]);
    const double w1 = std::atof(argv[9]), w2 = std::atof(argv[10]), w3 = std::atof(argv[11]);
    const double w4 = std::atof(argv[12]), w5 = std::atof(argv[13]), pen = std::atof(argv[14]);
    bool tv[5];
    for (int m = 0; m < 5; ++m) tv[m] = std::atoi(argv[15 + m]) != 0;
    const double slope_lo = std::atof(argv[20]), slope_hi = std::atof(argv[21]);
    const bool prune = std::atoi(argv[22]) != 0;
    const int repeats = std::atoi(argv[23]);
    const long n = rows * cols;
    std::vector<double> z(n), f2(n);
    std::vector<unsigned char> blocked(n);
    FILE* fh = std::fopen(argv[1], "rb");
    if (!fh || std::fread(z.data(), 8, n, fh) != (size_t)n ||
        std::fread(blocked.data(), 1, n, fh) != (size_t)n ||
        std::fread(f2.data(), 8, n, fh) != (size_t)n) {
        std::fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    std::fclose(fh);
    const double zg = z[gr * cols + gc];
    auto h = [&](long r, long c) {
        const double dx = (c - gc) * spacing, dy = (r - gr) * spacing, dz = z[r * cols + c] - zg;
        return w1 * std::sqrt(dx * dx + dy * dy + dz * dz);
    };
    auto smooth = [&](long r0, long c0, long r1, long c1) {
        if (r1 == gr && c1 == gc) return 0.0;
        const double ax = (c0 - gc) * spacing, ay = (r0 - gr) * spacing, az = z[r0 * cols + c0] - zg;
        const double bx = (c1 - gc) * spacing, by = (r1 - gr) * spacing, bz = z[r1 * cols + c1] - zg;
        const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
        return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), ax * bx + ay * by + az * bz) / M_PI;
    };
    double best = 1e300, cost = -1;
    long expanded = 0, path_nodes = 0;
    for (int rep = 0; rep < repeats; ++rep) {
        auto t0 = std::chrono::steady_clock::now();
        const long ns = n * K + 1, start = n * K;  // the last slot: the start, no direction
        double* g = static_cast<double*>(std::calloc(ns, sizeof(double)));
        int32_t* parent = static_cast<int32_t*>(std::calloc(ns, sizeof(int32_t)));  // id + 1; 0 unseen
        unsigned char* closed = static_cast<unsigned char*>(std::calloc(ns, 1));
        std::priority_queue<Entry> open;
        parent[start] = -1;
        open.push({h(sr, sc), 0.0, start});
        expanded = 0;
        cost = -1;
        long goal_state = -1;
        while (!open.empty()) {
            const Entry e = open.top();
            open.pop();
            const long s = e.id;
            if (closed[s]) continue;
            closed[s] = 1;
            long node, d0, t0, v0;
            if (s == start) {
                node = sr * cols + sc; d0 = 8; t0 = 0; v0 = 0;
            } else {
                node = s / K; const long sub = s % K; d0 = sub >> 2; t0 = (sub >> 1) & 1; v0 = sub & 1;
            }
            const long r = node / cols, c = node % cols;
            if (r == gr && c == gc) { cost = e.g; goal_state = s; break; }
            if (prune) {
                bool dominated = node == sr * cols + sc && s != start && t0 == 0 && v0 == 0 && e.g >= 0.0;
                for (long other = 0; other < K && !dominated; ++other) {
                    const long so = node * K + other;
                    if (so == s || parent[so] == 0) continue;
                    const long da = other >> 2, ta = (other >> 1) & 1, va = other & 1;
                    if (ta < t0 || va < v0) continue;
                    const double margin = da == d0 ? 0.0 : ta ? w4 : w4 * (pen + 1.0);
                    if (g[so] + margin <= e.g) dominated = true;
                }
                if (dominated) continue;
            }
            ++expanded;
            for (int d = 0; d < 8; ++d) {
                const long r1 = r + DR[d], c1 = c + DC[d];
                if (r1 < 0 || r1 >= rows || c1 < 0 || c1 >= cols || blocked[r1 * cols + c1]) continue;
                if ((d & 1) && (blocked[r1 * cols + c] || blocked[r * cols + c1])) continue;
                const long n1 = r1 * cols + c1;
                const double hd = (d & 1) ? spacing * std::sqrt(2.0) : spacing;
                const double dz = z[n1] - z[node];
                double step = w1 * std::sqrt(hd * hd + dz * dz) + w2 * f2[n1];
                if (w3 > 0.0) step += w3 * smooth(r, c, r1, c1);
                long t1 = t0, v1 = v0;
                if (d0 != 8) {
                    const int m = (d - d0) & 7;
                    if (tv[m < 8 - m ? m : 8 - m]) { step += w4 * (t0 ? 1.0 : pen + 1.0); t1 = 1; }
                }
                if (w5 > 0.0) {
                    const double beta = std::atan(dz / hd);
                    if (beta < slope_lo || beta > slope_hi) { step += w5 * (v0 ? 1.0 : pen + 1.0); v1 = 1; }
                }
                const long s1 = n1 * K + ((d << 2) | (t1 << 1) | v1);
                if (closed[s1]) continue;
                const double g1 = e.g + step;
                if (parent[s1] == 0 || g1 < g[s1]) {
                    g[s1] = g1;
                    parent[s1] = static_cast<int32_t>(s + 1);
                    open.push({g1 + h(r1, c1), g1, s1});
                }
            }
        }
        path_nodes = 0;
        for (long s = goal_state; s >= 0; s = parent[s] > 0 ? parent[s] - 1 : -1) ++path_nodes;
        std::free(g);
        std::free(parent);
        std::free(closed);
        double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (dt < best) best = dt;
    }
    std::printf("%.12g %ld %ld %.9f %ld\n", cost, expanded, path_nodes, best, peak_kib());
    return 0;
}
