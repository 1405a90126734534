// Baseline for benchmarks/bench_astar.py: textbook A* on an 8-connected occupancy grid, no
// corner cutting, step costs 1 and sqrt(2), octile heuristic, binary heap with lazy deletion,
// ties broken like maapf_mj's kernels (smaller f, then larger g, then smaller id).
//
// usage: astar_baseline GRID.bin ROWS COLS SR SC GR GC REPEATS
// GRID.bin: ROWS*COLS bytes, 1 = blocked. Prints: cost expanded best_seconds
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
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

int main(int argc, char** argv) {
    if (argc != 9) {
        std::fprintf(stderr, "usage: %s GRID.bin ROWS COLS SR SC GR GC REPEATS\n", argv[0]);
        return 2;
    }
    const long rows = std::atol(argv[2]), cols = std::atol(argv[3]);
    const long sr = std::atol(argv[4]), sc = std::atol(argv[5]);
    const long gr = std::atol(argv[6]), gc = std::atol(argv[7]);
    const int repeats = std::atoi(argv[8]);
    std::vector<unsigned char> blocked(rows * cols);
    FILE* fh = std::fopen(argv[1], "rb");
    if (!fh || std::fread(blocked.data(), 1, blocked.size(), fh) != blocked.size()) {
        std::fprintf(stderr, "cannot read %s\n", argv[1]);
        return 2;
    }
    std::fclose(fh);
    const double sqrt2 = std::sqrt(2.0);
    auto h = [&](long r, long c) {
        long dr = std::labs(r - gr), dc = std::labs(c - gc);
        return (dr > dc ? dr : dc) + (sqrt2 - 1.0) * (dr < dc ? dr : dc);
    };
    double best = 1e300, cost = -1;
    long expanded = 0;
    for (int rep = 0; rep < repeats; ++rep) {
        auto t0 = std::chrono::steady_clock::now();
        std::vector<double> g(rows * cols, std::numeric_limits<double>::infinity());
        std::vector<unsigned char> closed(rows * cols, 0);
        std::priority_queue<Entry> open;
        const long start = sr * cols + sc, goal = gr * cols + gc;
        g[start] = 0.0;
        open.push({h(sr, sc), 0.0, start});
        expanded = 0;
        cost = -1;
        while (!open.empty()) {
            Entry e = open.top();
            open.pop();
            if (closed[e.id]) continue;
            closed[e.id] = 1;
            if (e.id == goal) { cost = e.g; break; }
            ++expanded;
            const long r = e.id / cols, c = e.id % cols;
            for (int d = 0; d < 8; ++d) {
                const long r1 = r + DR[d], c1 = c + DC[d];
                if (r1 < 0 || r1 >= rows || c1 < 0 || c1 >= cols || blocked[r1 * cols + c1]) continue;
                if ((d & 1) && (blocked[r1 * cols + c] || blocked[r * cols + c1])) continue;
                const long s1 = r1 * cols + c1;
                if (closed[s1]) continue;
                const double g1 = e.g + ((d & 1) ? sqrt2 : 1.0);
                if (g1 < g[s1]) {
                    g[s1] = g1;
                    open.push({g1 + h(r1, c1), g1, s1});
                }
            }
        }
        double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (dt < best) best = dt;
    }
    std::printf("%.9f %ld %.9f\n", cost, expanded, best);
    return 0;
}
