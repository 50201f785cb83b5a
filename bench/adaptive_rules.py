"""On-line rules for `bake --adaptive`, tried on a uniform day without a
renderer (docs/adaptive.md, "Stand-ins that see the transport, tried").

    build/bin/bench_adaptive --uniform=BAKE --denoise --table=DAY.table    # once, 4-6 min
    blender -b --factory-startup -noaudio -P bench/transport_proxy.py -- BAKE/manifest.json DAY.npz
    /usr/bin/python3 bench/adaptive_rules.py DAY.table [--proxy DAY.npz [--proxy-scale S]
        [--proxy-noise-sigmas N]] [--preview-table PREVIEW.table] [--middle-allowance N]

--preview-table: the same table of a preview bake (the spec at a smaller
image and fewer samples) places the spans instead.

DAY.table holds the importer's judge (failing pixels) on every sunlit frame
inside every span of at most 24 steps, interpolated from the span's ends.
Every rule here renders frames, judges a span by one rendered frame inside it
against the interpolation of its ends (passing at --middle-allowance pixels,
default the bake's: the import's allowance less a sixth, rounded up) and
splits it there when that fails; spans longer than the table's are split
unjudged. Each line prints the frames rendered and the skipped frames that
fail the import's allowance when interpolated from their rendered
neighbours. Two outputs say what any test of a span from its ends and its
middle could reach: the bisection with an oracle for a test (a span
accepted where its halves skip nothing visible, which the bake cannot see
without rendering them), and, per span length, how often the middle frame's
verdict agrees with the halves'. The table's judge uses the importer's
exposure of the whole day, where the bake follows its frames as they come;
on the demo day the bisection here renders 116 frames (1 skipped failing)
at 5 pixels and 119 (none failing) at 4, which is what bench_adaptive
predicted of the real bake at 5 until the bake's middle judge took the
ends' noise into its band (2026-12-13, session 12: 109 frames). The table's
judge, and so every rule here, has the judged frame's own band only.
"""

import argparse
import signal
import sys

import numpy

LUMINANCE = numpy.array([0.2126, 0.7152, 0.0722])
# The real indirect light over the one-bounce proxy's, the mean over the
# demo day's view: the bounces after the first (--proxy-scale's default).
ONE_BOUNCE_SCALE = 2.2


class Day:
    def __init__(self, table_path):
        try:
            with open(table_path) as f:
                lines = [line for line in f if not line.startswith("#")]
        except OSError as error:
            sys.exit(f"adaptive_rules: {table_path}: {error.strerror}")
        head = lines[0].split() if lines else []
        if len(head) != 4 or head[0] != "frames" or head[2] != "allowance":
            sys.exit(f"adaptive_rules: {table_path}: not a bench_adaptive --table file")
        number = 1  # the header's line, for an error in it
        try:
            n, self.allowance = int(head[1]), int(head[3])
            self.usable = numpy.zeros(n, bool)
            self.minute = numpy.zeros(n, int)
            self.fails = {}
            for number, line in enumerate(lines[1:], start=2):
                values = list(map(int, line.split()))
                if number <= n + 1 and len(values) == 3:
                    t, usable, minute = values
                    self.usable[t], self.minute[t] = bool(usable), minute
                elif number > n + 1 and len(values) == 4:
                    a, t, b, pixels = values
                    self.fails[(a, t, b)] = pixels
                else:
                    raise ValueError(f"{len(values)} numbers")
        except (ValueError, IndexError) as error:
            sys.exit(f"adaptive_rules: {table_path}: line {number} (not counting comments): {error}")
        if len(lines) - 1 < n:
            sys.exit(f"adaptive_rules: {table_path}: the table ends after {len(lines) - 1} of its "
                     f"{n} frame lines")
        if not self.usable.any():
            sys.exit(f"adaptive_rules: {table_path}: no frame is usable (sunlit and rendered)")

    def failing_pixels(self, a, t, b):
        """Frame t from a and b; a span beyond the table fails."""
        return self.fails.get((a, t, b), sys.maxsize)

    def runs(self):
        runs, t, n = [], 0, len(self.usable)
        while t < n:
            if self.usable[t]:
                first = t
                while t + 1 < n and self.usable[t + 1]:
                    t += 1
                runs.append((first, t))
            t += 1
        return runs

    def skipped_failing(self, rendered):
        frames = sorted(rendered)
        skipped, failing = 0, []
        for a, b in zip(frames, frames[1:]):
            for t in range(a + 1, b):
                if self.usable[t]:
                    skipped += 1
                    if self.failing_pixels(a, t, b) > self.allowance:
                        failing.append((t, self.failing_pixels(a, t, b)))
        return skipped, failing

    def halves_pass(self, a, m, b):
        """Whether a span accepted at its rendered middle m skips nothing
        visible: every frame of [a, m] and of [m, b] passes the import's
        allowance, interpolated from its half's ends (skipped_failing() of
        the three frames rendered)."""
        return not self.skipped_failing({a, m, b})[1]

    def report(self, name, rendered):
        sunlit = int(self.usable.sum())
        skipped, failing = self.skipped_failing(rendered)
        listed = ", ".join(f"{t}: {p} px" for t, p in failing[:6]) + (" ..." if len(failing) > 6 else "")
        print(f"{name:52s} {len(rendered):4d} ({100 * len(rendered) / sunlit:5.1f} %)   "
              f"skipped failing {len(failing)} of {skipped}" + (f" ({listed})" if failing else ""))


def split_and_judge(day, allowance, choose=None, spans=None, vetoed=None):
    """The bake's loop over `spans` (default the day's sunlit runs): each open
    span [a, b] renders the frame choose(a, b) (default its middle, the
    bisection) and is accepted when that frame passes from a and b (at most
    `allowance` pixels, or allowance(b - a) when it is a function of the
    span's steps) and vetoed(a, m, b), when given, is false; else split
    there."""
    allowed = allowance if callable(allowance) else (lambda steps: allowance)
    rendered = set()
    for first, last in spans or day.runs():
        rendered |= {first, last}
        open_spans = [(first, last)]
        while open_spans:
            a, b = open_spans.pop()
            if b - a <= 1:
                continue
            m = choose(a, b) if choose else a + (b - a) // 2
            rendered.add(m)
            if day.failing_pixels(a, m, b) > allowed(b - a) or (vetoed and vetoed(a, m, b)):
                open_spans += [(a, m), (m, b)]
    return rendered


class Proxy:
    """Where the proxy says frame t departs from its interpolation from a and
    b: the view points whose one-bounce indirect light differs from the
    interpolation by more than `threshold` of the light there (direct +
    indirect, and the day's mean proxy level as a floor)."""

    def __init__(self, path, day, scale, noise_sigmas):
        data = numpy.load(path)
        self.indirect = (data["indirect"] @ LUMINANCE) * scale
        # A preview bake's noise (transport_proxy.py --bake), in quadrature
        # over the three frames; the ray-cast proxy has none.
        self.noise = (numpy.abs(data["noise"]) @ LUMINANCE) * scale if "noise" in data else None
        self.noise_sigmas = noise_sigmas
        self.direct = data["direct"] @ LUMINANCE
        if len(self.indirect) != len(day.usable):
            sys.exit(f"adaptive_rules: {path}: {len(self.indirect)} frames, the table {len(day.usable)}")
        self.floor = self.indirect[day.usable].mean()
        self.minute = day.minute
        self.cache = {}

    def departing(self, a, t, b, threshold):
        key = (a, t, b, threshold)
        if key not in self.cache:
            w = (self.minute[t] - self.minute[a]) / (self.minute[b] - self.minute[a])
            I, D = self.indirect, self.direct
            error = numpy.abs(I[t] - ((1 - w) * I[a] + w * I[b]))
            light = (1 - w) * (I[a] + D[a]) + w * (I[b] + D[b]) + self.floor
            allowed = threshold * light
            if self.noise is not None and self.noise_sigmas > 0:
                N = self.noise
                allowed = allowed + self.noise_sigmas * numpy.sqrt(
                    N[t] ** 2 + ((1 - w) * N[a]) ** 2 + (w * N[b]) ** 2)
            self.cache[key] = int((error > allowed).sum())
        return self.cache[key]

    def worst_in_centre(self, centre, threshold):
        """choose(): the frame in the central `centre` of the span where the
        proxy departs most (nearest the middle on ties)."""
        def choose(a, b):
            margin = max(1, int(numpy.ceil((b - a) * (1 - centre) / 2)))
            lo, hi = a + margin, b - margin
            if hi < lo:
                return a + (b - a) // 2
            return max((self.departing(a, t, b, threshold), -abs(2 * t - a - b), t)
                       for t in range(lo, hi + 1))[2]
        return choose

    def veto(self, threshold, most_departing):
        """vetoed(): a span whose halves have a frame with more than
        `most_departing` view points departing from the half's interpolation."""
        def vetoed(a, m, b):
            return any(self.departing(lo, t, hi, threshold) > most_departing
                       for lo, hi in ((a, m), (m, b)) for t in range(lo + 1, hi))
        return vetoed

    def placed_then_bisected(self, day, allowance, threshold, most_departing, max_gap=24):
        """The fewest span ends whose spans the proxy passes (no frame inside
        with more than `most_departing` view points departing), each span
        then bisected as the bake does."""
        def admits(a, b):
            return all(self.departing(a, t, b, threshold) <= most_departing for t in range(a + 1, b))

        rendered = set()
        for first, last in day.runs():
            spans = fewest_steps(first, last, max_gap, 1, admits)
            rendered |= split_and_judge(day, allowance, spans=spans)
        return rendered


def middle_verdicts(day, allowance):
    """The middle frame's verdict against what it stands for, per span
    length: over every span inside a sunlit run that the table holds, how
    often its middle passes (at `allowance` pixels from the span's ends), how
    often its halves pass (Day.halves_pass: what the bake then shows), and how
    often the two disagree either way."""
    print(f"the middle frame's verdict (<= {allowance} px) against its halves' (every frame "
          f"<= {day.allowance} px from its half's ends), spans inside the sunlit runs:")
    print(f"  {'steps':>6s} {'spans':>6s} {'middle passes':>14s} {'halves pass':>12s} "
          f"{'halves fail, middle passed':>27s} {'middle failed, halves pass':>27s}")
    for lo, hi in ((3, 4), (5, 6), (7, 8), (9, 12), (13, 16), (17, 24)):
        spans = middle = halves = both = 0
        for first, last in day.runs():
            for a in range(first, last + 1):
                for b in range(a + lo, min(a + hi, last) + 1):
                    m = a + (b - a) // 2
                    if (a, m, b) not in day.fails:
                        continue
                    passed = day.failing_pixels(a, m, b) <= allowance
                    inside = day.halves_pass(a, m, b)
                    spans += 1
                    middle += passed
                    halves += inside
                    both += passed and inside
        if spans:
            print(f"  {f'{lo}-{hi}':>6s} {spans:6d} {middle / spans:14.0%} {halves / spans:12.0%} "
                  f"{(middle - both) / max(1, middle):27.0%} {(halves - both) / max(1, halves):27.0%}")


def fewest_steps(first, last, max_gap, cost, admits):
    """The steps [(a, b), ...] from first to last rendering the fewest
    frames: adjacent frames (1 frame: b), or a span of at most max_gap steps
    that admits(a, b) (`cost` frames: b, and its middle where it has one).
    admits is asked only where the span would shorten the chain."""
    best = {first: (1, None)}  # frames on the chain to b, the step's start
    for b in range(first + 1, last + 1):
        best[b] = (best[b - 1][0] + 1, b - 1)
        for a in range(max(first, b - max_gap), b - 1):
            if best[a][0] + cost < best[b][0] and admits(a, b):
                best[b] = (best[a][0] + cost, a)
    steps, b = [], last
    while best[b][1] is not None:
        steps.append((best[b][1], b))
        b = best[b][1]
    return steps[::-1]


def auc(score, failing):
    """The chance that a failing entry scores above a passing one (ties half)."""
    order = numpy.argsort(score, kind="stable")
    ranks = numpy.empty(len(score))
    ranks[order] = numpy.arange(len(score))
    for value in numpy.unique(score):  # ties share their mean rank
        tied = score == value
        ranks[tied] = ranks[tied].mean()
    positives, negatives = failing.sum(), len(failing) - failing.sum()
    return (ranks[failing].sum() - positives * (positives - 1) / 2) / (positives * negatives)


def preview_placed(day, preview, allowance, most_middle, most_inside, max_gap=24):
    """Spans placed with the whole day at hand on a preview bake's table (the
    fewest frames whose spans' middles fail the preview's judge in at most
    `most_middle` pixels and each half's frames in at most `most_inside`),
    then judged at full size as the bake does: a span whose rendered middle
    fails has its halves bisected."""
    def inside(a, b):
        return all(preview.failing_pixels(a, t, b) <= most_inside for t in range(a + 1, b))

    def admits(a, b):
        m = a + (b - a) // 2
        return preview.failing_pixels(a, m, b) <= most_middle and inside(a, m) and inside(m, b)

    rendered = set()
    for first, last in day.runs():
        rendered.add(first)
        for a, b in fewest_steps(first, last, max_gap, 2, admits):
            rendered.add(b)
            if b - a > 1:
                m = a + (b - a) // 2
                rendered.add(m)
                if day.failing_pixels(a, m, b) > allowance:
                    rendered |= split_and_judge(day, allowance, spans=[(a, m), (m, b)])
    return rendered


def main():
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `| head` ends it quietly
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("table")
    parser.add_argument("--proxy", help="transport_proxy.py's OUT.npz for the same bake")
    parser.add_argument("--preview-table", help="bench_adaptive --table of a preview bake of the same day")
    parser.add_argument("--proxy-scale", type=float, default=ONE_BOUNCE_SCALE,
                        help="the proxy's indirect light times this (default: the one-bounce proxy's "
                             f"{ONE_BOUNCE_SCALE}; 1 for a preview bake's)")
    parser.add_argument("--proxy-noise-sigmas", type=float, default=0,
                        help="a preview's noise times this is not counted as departing (default 0)")
    parser.add_argument("--middle-allowance", type=int, help="pixels (default: the bake's)")
    args = parser.parse_args()
    day = Day(args.table)
    allowance = args.middle_allowance
    if allowance is None:
        allowance = day.allowance - (day.allowance + 5) // 6
    print(f"{args.table}: {int(day.usable.sum())} sunlit frames; middle frames pass with <= {allowance} "
          f"pixels, skipped frames with <= {day.allowance}")
    day.report("bisection (the bake's)", split_and_judge(day, allowance))
    # What the bisection would render if its test saw what the middle stands
    # for (the frames of both halves, which are not rendered): the bound on
    # any better test of a span from its two ends and its middle.
    day.report("bisection, accepted where the halves pass (oracle)",
               split_and_judge(day, sys.maxsize, vetoed=lambda a, m, b: not day.halves_pass(a, m, b)))
    middle_verdicts(day, allowance)
    for longest in (4, 6, 8):
        for long_allowance in (day.allowance, day.allowance + 4):
            day.report(f"bisection, {allowance} px to {longest} steps, {long_allowance} px above",
                       split_and_judge(day, lambda steps: allowance if steps <= longest else long_allowance))
    if args.preview_table:
        preview = Day(args.preview_table)
        if len(preview.usable) != len(day.usable):
            sys.exit(f"adaptive_rules: {args.preview_table}: {len(preview.usable)} frames, "
                     f"the table {len(day.usable)}")
        for most_middle, most_inside in ((0, 0), (0, 1), (1, 1), (1, 3), (2, 3), (3, 3)):
            day.report(f"placed on the preview (middle <= {most_middle}, halves <= {most_inside} px)",
                       preview_placed(day, preview, allowance, most_middle, most_inside))
    if not args.proxy:
        return
    proxy = Proxy(args.proxy, day, args.proxy_scale, args.proxy_noise_sigmas)
    entries = list(day.fails)
    failing = numpy.array([day.fails[e] > day.allowance for e in entries])
    length = numpy.array([b - a for a, _, b in entries], float)
    print(f"the table's frames failing from their span's ends: {failing.mean():.1%}; "
          f"ranked by the span's length, AUC {auc(length, failing):.2f}; by the view points "
          "where the proxy departs by more than a tenth of the light, AUC "
          f"{auc(numpy.array([proxy.departing(a, t, b, 0.1) for a, t, b in entries], float), failing):.2f}")
    for centre in (0.5, 0.4, 0.3):
        for threshold in (0.05, 0.1, 0.2):
            day.report(f"proxy's worst frame in the central {centre:.1f}, threshold {threshold}",
                       split_and_judge(day, allowance, proxy.worst_in_centre(centre, threshold)))
    for threshold in (0.1, 0.2, 0.4):
        for most in (5, 20, 60):
            day.report(f"spans placed by the proxy ({threshold}, <= {most} points), bisected",
                       proxy.placed_then_bisected(day, allowance, threshold, most))
    for most in (20, 60):
        day.report(f"bisection with the proxy's veto (0.1, <= {most} points)",
                   split_and_judge(day, allowance, vetoed=proxy.veto(0.1, most)))


if __name__ == "__main__":
    main()
