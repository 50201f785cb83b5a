#include "sunlapse/keyframes.h"

#include <algorithm>
#include <cassert>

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
                               const MiddleTest& middle_ok) {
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
            if (mid - a > 1) next.emplace_back(a, mid);
            if (b - mid > 1) next.emplace_back(mid, b);
        }
        open = std::move(next);
    }
    std::sort(rendered.begin(), rendered.end());
    return rendered;
}

}  // namespace sunlapse
