#include "sunlapse/keyframes.h"

#include <algorithm>
#include <cassert>
#include <limits>

namespace sunlapse {

std::vector<std::pair<int, int>> usable_runs(const std::vector<bool>& usable) {
    std::vector<std::pair<int, int>> runs;
    const int n = int(usable.size());
    for (int i = 0; i < n;) {
        if (!usable[i]) {
            ++i;
            continue;
        }
        int j = i;
        while (j + 1 < n && usable[j + 1]) ++j;
        runs.emplace_back(i, j);
        i = j + 1;
    }
    return runs;
}

std::vector<int> KeyframeSelector::bisect(int first, int last) const {
    assert(acceptable && first <= last &&
           "KeyframeSelector::bisect: needs a test and first <= last");
    std::vector<int> keys{first};
    if (last == first) return keys;
    // Depth-first, left half first, so keys come out in time order.
    std::vector<std::pair<int, int>> stack{{first, last}};
    while (!stack.empty()) {
        const auto [a, b] = stack.back();
        stack.pop_back();
        if (b - a <= 1 || acceptable(a, b)) {
            keys.push_back(b);
            continue;
        }
        const int mid = a + (b - a) / 2;
        stack.push_back({mid, b});
        stack.push_back({a, mid});
    }
    return keys;
}

std::vector<int> KeyframeSelector::select(const std::vector<bool>& usable) const {
    std::vector<int> keys;
    for (const auto& [first, last] : usable_runs(usable)) {
        const std::vector<int> run = bisect(first, last);
        keys.insert(keys.end(), run.begin(), run.end());
    }
    return keys;
}

std::vector<int> all_keyframes(const std::vector<bool>& usable) {
    std::vector<int> keys;
    for (int i = 0; i < int(usable.size()); ++i)
        if (usable[i]) keys.push_back(i);
    return keys;
}

std::vector<int> adaptive_bake(const std::vector<bool>& sun_up, const RenderFrames& render,
                               const MiddleTest& middle_ok, const HalfTest& half_ok) {
    std::vector<int> rendered;
    std::vector<std::pair<int, int>> open;
    std::vector<int> ends;
    for (const auto& [first, last] : usable_runs(sun_up)) {
        ends.push_back(first);
        if (last != first) ends.push_back(last);
        if (last - first > 1) open.emplace_back(first, last);
    }
    if (ends.empty()) return rendered;
    render(ends);
    rendered = ends;
    while (!open.empty()) {
        std::vector<int> middles;
        for (const auto& [a, b] : open) middles.push_back(a + (b - a) / 2);
        render(middles);
        rendered.insert(rendered.end(), middles.begin(), middles.end());
        std::vector<std::pair<int, int>> next;
        for (const auto& [a, b] : open) {
            const int mid = a + (b - a) / 2;
            if (middle_ok(a, mid, b)) continue;
            if (mid - a > 1 && !(half_ok && half_ok(a, mid, b, Half::First)))
                next.emplace_back(a, mid);
            if (b - mid > 1 && !(half_ok && half_ok(a, mid, b, Half::Second)))
                next.emplace_back(mid, b);
        }
        open = std::move(next);
    }
    std::sort(rendered.begin(), rendered.end());
    return rendered;
}

namespace {

// One run's shortest chain from first to last, indexed by t - first:
// best = the fewest frames rendered on [first, t] with t rendered, from = the
// rendered frame the last step to t started at, middle = the middle frame
// that step rendered (-1: none).
struct Chain {
    std::vector<int> best, from, middle;
};

std::vector<int> walk_back(const Chain& c, int first, int last) {
    std::vector<int> frames;
    for (int t = last; t != first; t = c.from[std::size_t(t - first)]) {
        frames.push_back(t);
        if (c.middle[std::size_t(t - first)] >= 0) frames.push_back(c.middle[std::size_t(t - first)]);
    }
    frames.push_back(first);
    std::sort(frames.begin(), frames.end());
    return frames;
}

// `step(a, b, chain)` offers the chain's ways to reach b from an a < b.
template <typename Step>
std::vector<int> shortest_chains(const std::vector<bool>& usable, Step step) {
    std::vector<int> frames;
    for (const auto& [first, last] : usable_runs(usable)) {
        const std::size_t n = std::size_t(last - first + 1);
        Chain c{std::vector<int>(n, std::numeric_limits<int>::max()), std::vector<int>(n, -1),
                std::vector<int>(n, -1)};
        c.best[0] = 1;
        for (int b = first + 1; b <= last; ++b) step(first, b, c);
        const std::vector<int> run = walk_back(c, first, last);
        frames.insert(frames.end(), run.begin(), run.end());
    }
    return frames;
}

void offer(Chain& c, int first, int a, int b, int added, int middle) {
    const int cost = c.best[std::size_t(a - first)] + added;
    if (cost < c.best[std::size_t(b - first)]) {
        c.best[std::size_t(b - first)] = cost;
        c.from[std::size_t(b - first)] = a;
        c.middle[std::size_t(b - first)] = middle;
    }
}

}  // namespace

std::vector<int> fewest_frames(const std::vector<bool>& usable, const IntervalTest& all_inside_pass,
                               int max_gap) {
    assert(all_inside_pass && max_gap >= 1 && "fewest_frames: needs a test and a gap");
    return shortest_chains(usable, [&](int first, int b, Chain& c) {
        // The cost is compared before the test, which is the expensive part.
        for (int a = b - 1; a >= std::max(first, b - max_gap); --a)
            if (c.best[std::size_t(a - first)] + 1 < c.best[std::size_t(b - first)] &&
                (b - a == 1 || all_inside_pass(a, b)))
                offer(c, first, a, b, 1, -1);
    });
}

std::vector<int> fewest_middle_verified_frames(const std::vector<bool>& usable,
                                               const IntervalTest& all_inside_pass,
                                               const MiddleTest& middle_ok, int max_gap) {
    assert(all_inside_pass && middle_ok && max_gap >= 1 &&
           "fewest_middle_verified_frames: needs two tests and a gap");
    return shortest_chains(usable, [&](int first, int b, Chain& c) {
        offer(c, first, b - 1, b, 1, -1);  // adjacent frames: nothing to judge
        for (int a = b - 2; a >= std::max(first, b - 2 * max_gap); --a)
            // The middle, or either of the two of an odd span.
            for (int m = a + (b - a) / 2; m <= a + (b - a + 1) / 2; ++m) {
                if (c.best[std::size_t(a - first)] + 2 >= c.best[std::size_t(b - first)]) break;
                if (m - a > max_gap || b - m > max_gap) continue;
                if ((m - a == 1 || all_inside_pass(a, m)) && (b - m == 1 || all_inside_pass(m, b)) &&
                    middle_ok(a, m, b))
                    offer(c, first, a, b, 2, m);
            }
    });
}

}  // namespace sunlapse
