#!/usr/bin/env python3
# SPDX-License-Identifier: GPL-3.0-or-later
"""Turns the JSON written by scripts/bench into docs/BENCHMARKS.md and the plots in docs/bench/.

    python3 bench/report.py RESULTS_DIR [--out docs/BENCHMARKS.md] [--plots docs/bench] [--notes docs/bench/NOTES.md]

RESULTS_DIR (build/bench-results) holds machine.json, sections.tsv, ingest/*.json (chimera ingest
--json), weights.json (autoweights_vs_blender.py), merge.json (bench_merge), gbench_*.json (Google
Benchmark programs), evolve.json, fabricate.json and scaling.json. A missing file makes its section
say so instead of failing. Every number on the page comes from these files; the hand-written context
(what a number means, history, peers) comes from NOTES.md, whose "## Name" sections are appended to
the generated section of the same name ("## Intro" goes under the title). Plots need matplotlib
(Debian python3-matplotlib); without it the page is written without them.
"""
import argparse
import glob
import json
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SECTIONS = ['ingest', 'weights', 'merge', 'micro', 'evolve', 'fabricate', 'scaling']
TITLES = {'ingest': 'Ingest', 'weights': 'Bone heat against Blender', 'merge': 'Merge',
          'micro': 'Micro-benchmarks', 'evolve': 'Evolve', 'fabricate': 'Fabricate', 'scaling': 'Scaling'}

try:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
except ImportError:  # the page still gets written
    plt = None


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def fmt(x, digits=2):
    if x is None:
        return '–'
    if isinstance(x, float) and (math.isnan(x) or math.isinf(x)):
        return '–'
    return ('%.' + str(digits) + 'f') % x


def read_notes(path):
    """NOTES.md split at '## ' headings, keyed by the lower-cased heading (a section's title, or 'intro')."""
    notes, key = {}, None
    if not os.path.exists(path):
        return notes
    for line in open(path):
        if line.startswith('## '):
            key = line[3:].strip().lower()
            notes[key] = []
        elif key:
            notes[key].append(line.rstrip('\n'))
    return {k: '\n'.join(v).strip() for k, v in notes.items()}


def fit_slope(xs, ys):
    """Least-squares slope of log y against log x (the exponent k of y ~ x^k)."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x and y and x > 0 and y > 0]
    if len(pts) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx if sxx > 0 else None


INGEST_STEPS = ['watertight', 'frame', 'rig', 'weights', 'label', 'segment', 'symmetry', 'check']  # pipeline order


def ordered_steps(dicts):
    """The ingest steps present in any of the dicts, in pipeline order (the JSON's keys are sorted)."""
    seen = set()
    for d in dicts:
        seen.update(k for k in d if k != 'total')
    return [k for k in INGEST_STEPS if k in seen] + sorted(seen - set(INGEST_STEPS))


class Page:
    def __init__(self, res, plots, out):
        self.res, self.plots, self.out = res, plots, out
        self.lines, self.summary = [], []
        self.sections = {}
        for line in open(os.path.join(res, 'sections.tsv')) if os.path.exists(os.path.join(res, 'sections.tsv')) else []:
            f = line.rstrip('\n').split('\t')
            if len(f) >= 5:
                self.sections[f[0]] = {'start': int(f[1]), 'end': int(f[2]), 'load': f[3], 'status': f[4]}

    def add(self, *ls):
        self.lines.extend(ls)

    def plot_link(self, name, alt):
        rel = os.path.relpath(os.path.join(self.plots, name), os.path.dirname(os.path.abspath(self.out)))
        self.add('', '![%s](%s)' % (alt, rel), '')

    def save(self, fig, name):
        fig.tight_layout()
        fig.savefig(os.path.join(self.plots, name), dpi=90)
        plt.close(fig)

    def section_line(self, key):
        s = self.sections.get(key)
        if not s:
            return 'Not run in this run of `scripts/bench`.'
        return 'Ran %s, for %d s; load average %s at its end%s.' % (
            time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime(s['start'])), s['end'] - s['start'], s['load'], '' if s['status'] == 'ok' else ' — **the section failed**, see build/bench-results/%s.log' % key)


# ---------------------------------------------------------------------------------------------- ingest
def ingest(p):
    rows = []
    for path in sorted(glob.glob(os.path.join(p.res, 'ingest', '*.json'))):
        r = load(path)
        if isinstance(r, list) and r:
            rows.append(r[0])
    p.add('Command: `chimera ingest FILE --repo FRESH --json` per bundled character, one run each; wall seconds per',
          'step as `ingest_character` reports them (`report.seconds`). ' + p.section_line('ingest'), '')
    if not rows:
        p.add('No results.')
        return
    steps = ordered_steps(r['report']['seconds'] for r in rows)
    p.add('| file | class | triangles in | out | joints | total s | ' + ' | '.join(steps) + ' |',
          '|---|---|---:|---:|---:|---:|' + '---:|' * len(steps))
    for r in rows:
        s = r['report']['seconds']
        wt = r['report'].get('watertight', {})
        p.add('| %s | %s | %d | %d | %d | %s | %s |' % (
            r['file'].replace('data/', ''), r.get('class', ''), wt.get('faces_before', 0), r['triangles'], r['joints'],
            fmt(s.get('total')), ' | '.join(fmt(s[k]) if k in s else '–' for k in steps)))
        name = os.path.basename(r['file'])
        if name == 'camel.off':
            p.summary.append(('ingest, 20k-triangle character (camel)', '≤ 3 s (3)', '%s s' % fmt(s.get('total')), '#ingest'))
        if name == 'armadillo.off':
            p.summary.append(('ingest, 52k-triangle armadillo', '≤ 10 s (3)', '%s s' % fmt(s.get('total')), '#ingest'))
    wrapped = [os.path.basename(r['file']) for r in rows if r['report'].get('watertight', {}).get('wrap_used')]
    if wrapped:
        p.add('', 'Alpha-wrapped (their watertight step rebuilt the surface): ' + ', '.join(wrapped) + '.')
    if plt:
        fig, ax = plt.subplots(figsize=(9, 4))
        names = [os.path.basename(r['file']) for r in rows]
        bottom = [0.0] * len(rows)
        for k in steps:
            vals = [r['report']['seconds'].get(k, 0.0) for r in rows]
            ax.barh(names, vals, left=bottom, label=k)
            bottom = [a + b for a, b in zip(bottom, vals)]
        ax.set_xlabel('wall seconds')
        ax.set_title('chimera ingest, per step')
        ax.invert_yaxis()
        ax.legend(fontsize=8, ncol=2)
        p.save(fig, 'ingest.png')
        p.plot_link('ingest.png', 'ingest time per character, split by step')


# --------------------------------------------------------------------------------------------- weights
def weights(p):
    w = load(os.path.join(p.res, 'weights.json'))
    if not w:
        if p.sections.get('weights', {}).get('status') == 'ok':
            p.add('**Skipped**: Blender is not installed. Install it with `scripts/bootstrap --with-blender` (Debian',
                  'package `blender`) and rerun `make bench` (or `scripts/bench build --only weights`).')
        else:
            p.add('No results. ' + p.section_line('weights'))
        p.summary.append(('bone heat vs Blender automatic weights', 'no slower (3)', 'skipped (no Blender)', '#bone-heat-against-blender'))
        return
    p.add('Command: `python3 bench/autoweights_vs_blender.py --build build --json FILE` (median of %d runs of each tool, back' % w['repeat'],
          'to back in one run, on the same OBJ and the same bone segments; only `bone_heat()` and only Blender\'s',
          '`parent_set(type=\'ARMATURE_AUTO\')` are timed), Blender %s. It also rewrites' % w['blender_version'],
          '[BENCHMARKS_weights.md](BENCHMARKS_weights.md) (per-vertex disagreements, heat-constant sweep). ' + p.section_line('weights'), '',
          '| case | triangles | joints | chimera ms | Blender ms | Blender / chimera | CPU ratio | mean ½L1 | mean \\|Δw\\| | dominant joint agrees |',
          '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|')
    ratios = []
    for r in w['cases']:
        c, b, m = r['chimera'], r['blender'], r['metrics']
        ratio = b['ms_median'] / c['ms_median']
        ratios.append(ratio)
        p.add('| %s | %d | %d | %.0f | %.0f | %.1f | %.1f | %.3f | %.4f | %.3f |' % (
            r['title'], c['triangles'], c['joints'], c['ms_median'], b['ms_median'], ratio,
            b['cpu_ms_median'] / max(c['cpu_ms_median'], 1e-9), m['mean_half_l1'], m['mean_abs_entry'], m['dominant_agree']))
    if ratios:
        p.summary.append(('bone heat vs Blender automatic weights', 'no slower (3)',
                          '%.1f–%.1f× faster' % (min(ratios), max(ratios)), '#bone-heat-against-blender'))
    p.add('', '"mean ½L1": mean over vertices of ½·Σ_j |w_chimera − w_Blender| (0 identical, 1 disjoint); "mean |Δw|": mean',
          'over all #V×#J entries; "dominant": share of vertices whose largest weight is on the same joint.')
    if plt and w['cases']:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.5))
        names = [r['case'] for r in w['cases']]
        x = range(len(names))
        a1.bar([i - 0.2 for i in x], [r['chimera']['ms_median'] for r in w['cases']], 0.4, label='chimera bone heat')
        a1.bar([i + 0.2 for i in x], [r['blender']['ms_median'] for r in w['cases']], 0.4, label='Blender automatic')
        a1.set_xticks(list(x), names)
        a1.set_ylabel('ms (median)')
        a1.legend(fontsize=8)
        a1.set_title('time')
        a2.bar(names, [r['metrics']['mean_half_l1'] for r in w['cases']], color='gray')
        a2.set_ylabel('mean ½L1 weight difference')
        a2.set_title('difference (0 = identical)')
        p.save(fig, 'weights.png')
        p.plot_link('weights.png', 'bone heat against Blender: time and weight difference')


# ----------------------------------------------------------------------------------------------- merge
def merge(p):
    m = load(os.path.join(p.res, 'merge.json'))
    p.add('Command: `build/bench/bench_merge --json FILE` (fixtures in tests/merge/rigged_shapes.hpp: a 20100-face body tube',
          'with 3 joints and a 20080-face head tube with 2, each skinned by a full bone heat first; timed: `merge_models`,',
          'surface + skeleton + weights, I/O excluded). ' + p.section_line('merge'), '')
    if not m:
        p.add('No results.')
        return
    b = m['budget']
    p.add('Two 20k-triangle characters (%d + %d faces, loops %d × %d), median of %d:' % (
        b['main_faces'], b['part_faces'], b['m'], b['n'], m['repeat']), '',
        '| total ms (fastest; CPU) | surface | skeleton | weights (carry, BVH, dirty flood, local heat) | local update ms | full bone heat ms | speed-up | region |',
        '|---:|---:|---:|---:|---:|---:|---:|---:|',
        '| %.1f (%.1f; %s) | %.1f | %.2f | %.1f (%.1f, %.1f, %.1f, %.1f) | %.1f | %.1f | %.1f× | %d of %d vertices |' % (
            b['total_ms'], b['fastest_ms'], fmt(b.get('cpu_ms'), 1), b['surface_ms'], b['skeleton_ms'], b['weights_ms'], b['carry_ms'], b['occluder_ms'],
            b['dirty_ms'], b['heat_ms'], b['local_ms'], b['full_ms'], b['speedup'], b['region_vertices'], b['vertices']),
        '', 'The local update (dirty flood + local bone heat) against a full bone heat of the merged mesh: max |Δw| %.4f,' % b['max_difference'],
        'mean %.5f in the region.' % b['mean_difference'], '')
    p.summary.append(('merge of two 20k-triangle characters', '≤ 50 ms (4)',
                      '%.1f ms median, fastest %.1f ms%s' % (b['total_ms'], b['fastest_ms'],
                                                             ', CPU %.1f ms' % b['cpu_ms'] if 'cpu_ms' in b else ''), '#merge'))
    p.summary.append(('local weights update vs full bone heat', '≥ 10× (4)', '%.1f×' % b['speedup'], '#merge'))
    if m.get('surface_variants'):
        p.add('| surface merge variant | ms |', '|---|---:|')
        for v in m['surface_variants']:
            p.add('| %s | %.2f |' % (v['variant'], v['ms']))
        p.add('')
    br = m.get('bridge', [])
    slope_b = fit_slope([r['mn'] for r in br], [r['ms'] for r in br])
    p.add('Bridge triangulation against loop length (median ms):', '', '| m | n | m·n | ms |', '|---:|---:|---:|---:|')
    for r in br:
        p.add('| %d | %d | %d | %.3f |' % (r['m'], r['n'], r['mn'], r['ms']))
        if r['m'] == 200 and r['n'] == 200:
            p.summary.append(('bridge between two 200-vertex loops', '≤ 5 ms (4)', '%.2f ms' % r['ms'], '#merge'))
    if slope_b is not None:
        p.add('', 'Fitted: time ∝ (m·n)^%.2f.' % slope_b)
    ms = m.get('mesh', [])
    slope_m = fit_slope([r['faces'] for r in ms], [r['total_ms'] for r in ms])
    p.add('', 'Whole merge against mesh size (loops 64 × 48, median ms):', '',
          '| faces (main + part) | total | fastest | surface | skeleton | weights | region vertices |', '|---:|---:|---:|---:|---:|---:|---:|')
    for r in ms:
        p.add('| %d | %.2f | %.2f | %.2f | %.3f | %.2f | %d |' % (r['faces'], r['total_ms'], r['fastest_ms'], r['surface_ms'],
                                                              r['skeleton_ms'], r['weights_ms'], r['region_vertices']))
    if slope_m is not None:
        p.add('', 'Fitted: total ∝ faces^%.2f.' % slope_m)
    if plt and (br or ms):
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
        if br:
            bs = sorted(br, key=lambda r: r['mn'])
            a1.loglog([r['mn'] for r in bs], [r['ms'] for r in bs], 'o-', label='bridge (slope %s)' % fmt(slope_b))
            a1.set_xlabel('m·n (loop vertices)')
            a1.set_ylabel('ms')
            a1.set_title('bridge triangulation vs loop length')
            a1.legend(fontsize=8)
        if ms:
            F = [r['faces'] for r in ms]
            for key, lab in (('total_ms', 'total'), ('surface_ms', 'surface'), ('weights_ms', 'weights (local update)')):
                a2.loglog(F, [r[key] for r in ms], 'o-', label='%s (slope %s)' % (lab, fmt(fit_slope(F, [r[key] for r in ms]))))
            a2.loglog([b['main_faces'] + b['part_faces']], [b['full_ms']], 'k^',
                      label='full bone heat, 20k + 20k (%.1f× the local update)' % b['speedup'])
            a2.loglog([b['main_faces'] + b['part_faces']], [b['local_ms']], 'kv', label='local update, 20k + 20k')
            a2.set_xlabel('faces (main + part)')
            a2.set_ylabel('ms')
            a2.set_title('merge vs mesh size')
            a2.legend(fontsize=7)
        p.save(fig, 'merge.png')
        p.plot_link('merge.png', 'merge time against loop length and mesh size')


# ----------------------------------------------------------------------------------------------- micro
def micro(p):
    files = sorted(glob.glob(os.path.join(p.res, 'gbench_*.json')))
    p.add('Google Benchmark programs (`build/bench/bench_NAME --benchmark_min_time=0.2 --benchmark_out=FILE`), mean',
          'real time per iteration; counters as the programs report them. ' + p.section_line('micro'), '')
    if not files:
        p.add('No results.')
        return
    for path in files:
        g = load(path)
        if not g:
            continue
        prog = os.path.basename(path)[len('gbench_'):-len('.json')]
        p.add('**bench_%s**' % prog, '', '| benchmark | real | CPU | counters |', '|---|---:|---:|---|')
        for b in g.get('benchmarks', []):
            if b.get('run_type') == 'aggregate':
                continue
            skip = {'name', 'family_index', 'per_family_instance_index', 'run_name', 'run_type', 'repetitions',
                    'repetition_index', 'threads', 'iterations', 'real_time', 'cpu_time', 'time_unit', 'aggregate_name',
                    'aggregate_unit', 'big_o', 'rms', 'label', 'error_occurred', 'error_message'}
            counters = ', '.join('%s %s' % (k, ('%.4g' % v) if isinstance(v, float) else v) for k, v in b.items() if k not in skip)
            unit = b.get('time_unit', 'ns')
            p.add('| %s | %.3g %s | %.3g %s | %s |' % (b['name'], b['real_time'], unit, b['cpu_time'], unit, counters))
            if b['name'] == 'BM_Sample100PosesLBS':
                p.summary.append(('sampling 100 poses of a 20k-triangle creature, skinning included', '≤ 50 ms (6)',
                                  '%.1f ms wall, %.1f ms CPU (LBS)' % (to_ms(b['real_time'], unit), to_ms(b['cpu_time'], unit)), '#micro-benchmarks'))
        p.add('')


def to_ms(v, unit):
    return v * {'ns': 1e-6, 'us': 1e-3, 'ms': 1.0, 's': 1e3}.get(unit, 1.0)


# ---------------------------------------------------------------------------------------------- evolve
def evolve(p):
    e = load(os.path.join(p.res, 'evolve.json'))
    p.add('Command: `build/bench/bench_evolve --json FILE` (two characters from tests/shared\'s capsule humanoid and',
          'quadruped, meshed to about 20k triangles and ingested, not timed; timed: `evolve_generation` of 12 on 2',
          'threads, then the 12 thumbnails, then each tool alone on one thread). ' + p.section_line('evolve'), '')
    if not e:
        p.add('No results.')
        return
    ins = ', '.join('%s %d triangles, %d joints, %d parts' % (i['name'], i['triangles'], i['joints'], i['parts']) for i in e.get('inputs', []))
    p.add('Inputs: %s.' % ins, '',
          '| suggestions | threads | generation wall s | CPU s | candidates tried | failed | implausible | diversity | 12 thumbnails s |',
          '|---:|---:|---:|---:|---:|---:|---:|---:|---:|',
          '| %d | %d | %.2f | %.2f | %d | %d | %d | %.4f | %.2f |' % (
              e['suggestions'], e['threads'], e['generation_s'], e['generation_cpu_s'], e['candidates'], e['failed'],
              e['implausible'], e['diversity'], e['thumbnails_s']), '')
    p.summary.append(('evolve: a generation of 12 from 20k-triangle characters', '≤ 2 s (5)',
                      '%.2f s wall, %.2f s CPU on %d threads' % (e['generation_s'], e['generation_cpu_s'], e['threads']), '#evolve'))
    p.summary.append(('evolve: 12 thumbnails, 256×256 OSMesa', 'reported (5)', '%.2f s' % e['thumbnails_s'], '#evolve'))
    tools = e.get('tools', [])
    if tools:
        p.add('Each tool alone (one thread):', '', '| tool | part | on | s | of which the result check s | ok |', '|---|---|---|---:|---:|---|')
        for t in tools:
            p.add('| %s | %s | %s | %.3f | %.3f | %s |' % (t['tool'], t['label'], t['parent'], t['s'], t['check_s'], 'yes' if t['ok'] else 'no'))
    if plt:
        fig, ax = plt.subplots(figsize=(7, 3.2))
        names = ['generation (wall)', 'generation (CPU)', '12 thumbnails'] + ['%s %s' % (t['tool'], t['label']) for t in tools]
        vals = [e['generation_s'], e['generation_cpu_s'], e['thumbnails_s']] + [t['s'] for t in tools]
        ax.barh(names, vals, color=['C0', 'C0', 'C1'] + ['C2'] * len(tools))
        ax.axvline(2.0, color='r', ls='--', lw=1, label='budget for a generation (2 s)')
        ax.invert_yaxis()
        ax.set_xlabel('seconds')
        ax.legend(fontsize=8)
        ax.set_title('evolve: one generation of %d' % e['suggestions'])
        p.save(fig, 'evolve.png')
        p.plot_link('evolve.png', 'evolve: time per generation and per tool')


# ------------------------------------------------------------------------------------------- fabricate
def fox_runs(res):
    """bench_fabricate's Fox runs at every subdivision level measured (fabricate_xK.json), by size."""
    runs = {}
    for path in glob.glob(os.path.join(res, 'fabricate_x*.json')):
        f = load(path)
        if f:
            runs[f['subdivisions']] = f
    return [runs[k] for k in sorted(runs)]


def fabricate(p):
    f = load(os.path.join(p.res, 'fabricate.json'))
    p.add('Command: `build/bench/bench_fabricate --character cesium_man --json FILE` (the ingested CesiumMan,',
          'midpoint-subdivided once to 20k triangles, weights interpolated; three key poses of the standing clip',
          'animate makes (`survey_motion`, as `chimera animate --survey`); `fabricate_model` timed whole, booleans',
          'included, steps from `FabricationResult::timings`). ' + p.section_line('fabricate'), '')
    if not f:
        p.add('No results.')
        return
    p.add('%d triangles, %.0f mm tall, %d pieces, %d joints kept: **%.2f s** total.' % (
        f['triangles'], f['height_mm'], f['pieces'], f['joints_kept'], f['total_s']), '',
        '| step | s | share |', '|---|---:|---:|')
    for s in f['steps']:
        p.add('| %s | %.3f | %.0f%% |' % (s['step'], s['s'], 100 * s['s'] / max(f['total_s'], 1e-9)))
    p.add('', 'Balance (signed distance of the projected centre of mass to the support polygon\'s boundary, positive',
          'inside; a pose stands when it reaches %.1f mm):' % f['min_margin_mm'], '',
          '| pose | margin before carving mm | after mm | best possible mm | tipped to rest ° |', '|---|---:|---:|---:|---:|')
    for b in f['balance']:
        p.add('| %s | %.2f | %.2f | %.2f | %.1f |' % (b['pose'], b['margin_before_mm'], b['margin_after_mm'], b['best_margin_mm'], b['tilt_deg']))
    p.add('', 'Failing poses %d, carved %.0f mm³; smallest clearance between pieces %.2f mm, thinnest wall %.2f mm.' % (
        f['failing_poses'], f['carved_volume_mm3'], f['min_clearance_mm'], f['min_wall_mm']))
    runs = fox_runs(p.res)
    if len(runs) > 1:
        steps = [x['step'] for x in runs[-1]['steps']]
        p.add('', 'The same against size (the Fox at each subdivision level measured; plotted under [Scaling](#scaling)), seconds:', '',
              '| subdivisions | triangles | pieces | total (CPU) | ' + ' | '.join(steps) + ' | min balance margin mm |',
              '|' + '---:|' * (5 + len(steps)))
        for x in runs:
            st = {y['step']: y['s'] for y in x['steps']}
            p.add('| %d | %d | %d | %s (%s) | %s | %s |' % (
                x['subdivisions'], x['triangles'], x['pieces'], fmt(x['total_s']), fmt(x.get('total_cpu_s')),
                ' | '.join(fmt(st.get(k), 3) for k in steps), fmt(min((b['margin_after_mm'] for b in x['balance']), default=None))))
    p.summary.append(('fabricate: %dk-triangle %s, 3 poses' % (round(f['triangles'] / 1000), f.get('character', 'fox')), '≤ 20 s for 20k (7)',
                      '%.1f s, %d of %d poses balanced' % (f['total_s'], len(f['balance']) - f['failing_poses'], len(f['balance'])), '#fabricate'))
    if plt:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.5))
        a1.barh([s['step'] for s in f['steps']], [s['s'] for s in f['steps']])
        a1.invert_yaxis()
        a1.set_xlabel('seconds')
        a1.set_title('fabricate, per step (%d triangles)' % f['triangles'])
        names = [b['pose'] for b in f['balance']]
        x = range(len(names))
        a2.bar([i - 0.2 for i in x], [b['margin_before_mm'] for b in f['balance']], 0.4, label='before carving')
        a2.bar([i + 0.2 for i in x], [b['margin_after_mm'] for b in f['balance']], 0.4, label='after')
        a2.axhline(f['min_margin_mm'], color='r', ls='--', lw=1, label='needed')
        a2.set_xticks(list(x), names, fontsize=8)
        a2.set_ylabel('balance margin (mm)')
        a2.legend(fontsize=8)
        a2.set_title('balance margins')
        p.save(fig, 'fabricate.png')
        p.plot_link('fabricate.png', 'fabricate: time per step and balance margins')


# --------------------------------------------------------------------------------------------- scaling
def scaling(p):
    s = load(os.path.join(p.res, 'scaling.json'))
    p.add('Command: `build/bench/bench_scaling --json FILE`. ' + p.section_line('scaling'), '')
    if not s or not s.get('sizes'):
        p.add('No results.')
        return
    rows = s['sizes']
    p.add('One character, %s (%d triangles), decimated (CGAL edge collapse) to the smallest size and Loop-subdivided' % (
        s['character'], s['input_triangles']),
        '(CGAL) to the others, so each size is the same surface. One run of each stage per size, wall seconds (CPU seconds',
        'of all threads in brackets for the whole stages). Merge: `merge_part` of the character\'s own %s onto itself.' % s.get('merge_part', 'head'),
        'Fabricate: `fabricate_model` at %.0f mm of the rest pose (its automatic walk as the motion), only up to %d' % (
            max([r.get('fabricate_height_mm', 0) for r in rows] + [0]), s['fabricate_max']),
        'triangles (it grows faster than the rest and would dominate the run).', '')
    steps = ordered_steps(r.get('ingest_steps', {}) for r in rows)
    p.add('| triangles | ingested | joints | ingest total | ' + ' | '.join('ingest: ' + k for k in steps) +
          ' | bone heat | merge | fabricate |', '|' + '---:|' * (7 + len(steps)))
    def both(r, key):
        if key not in r:
            return '–'
        return '%s (%s)' % (fmt(r[key]), fmt(r.get(key.replace('_s', '_cpu_s'))))
    for r in rows:
        st = r.get('ingest_steps', {})
        p.add('| %d | %s | %s | %s | %s | %s | %s | %s |' % (
            r['triangles'], r.get('ingested_triangles', '–'), r.get('joints', '–'), both(r, 'ingest_s'),
            ' | '.join(fmt(st.get(k)) for k in steps), both(r, 'bone_heat_s'),
            both(r, 'merge_s') + (' failed' if 'merge_error' in r else ''),
            both(r, 'fabricate_s') + (' failed' if 'fabricate_error' in r else '')))
    errors = [(r['triangles'], k, r[k]) for r in rows for k in ('ingest_error', 'merge_error', 'fabricate_error', 'bone_heat_error') if k in r]
    if errors:
        p.add('', 'Failures (the stage\'s own error; kept out of the fits):', '')
    for t, k, msg in errors:
        p.add('- %d triangles, %s: %s' % (t, k.replace('_error', ''), msg))
    series = [('ingest total', 'ingest_s', None), ('bone heat', 'bone_heat_s', None),
              ('merge (own %s)' % s.get('merge_part', 'head'), 'merge_s', 'merge_error'),
              ('fabricate, %s' % s['character'].split('.')[0], 'fabricate_s', 'fabricate_error')]
    series += [('ingest: ' + k, None, k) for k in steps]
    fitted = []
    for name, key, extra in series:
        if key:
            pts = [(r['triangles'], r[key]) for r in rows if key in r and not (extra and extra in r)]
        else:
            pts = [(r['triangles'], r['ingest_steps'][extra]) for r in rows if extra in r.get('ingest_steps', {})]
        pts = [q for q in pts if q[1] > 0]
        k = fit_slope([q[0] for q in pts], [q[1] for q in pts])
        fitted.append((name, pts, k))
    fox = [(x['triangles'], x['total_s']) for x in fox_runs(p.res)]
    if len(fox) > 1:
        fitted.insert(4, ('fabricate, Fox (see Fabricate)', fox, fit_slope([q[0] for q in fox], [q[1] for q in fox])))
    p.add('', 'Fitted exponent k of time ∝ triangles^k (least squares on log-log, all sizes measured):', '',
          '| stage | k | sizes |', '|---|---:|---:|')
    for name, pts, k in fitted:
        p.add('| %s | %s | %d |' % (name, fmt(k), len(pts)))
    if plt:
        fig, ax = plt.subplots(figsize=(11, 5))
        for i, (name, pts, k) in enumerate(fitted):
            if not pts:
                continue
            ls = ':' if name.startswith('ingest: ') else '--' if 'Fox' in name else '-'
            ax.loglog([q[0] for q in pts], [q[1] for q in pts], ('s' if 'Fox' in name else 'o') + ls,
                      label='%s (k = %s)' % (name, fmt(k)), ms=4, color=plt.cm.tab20(i % 20))
        xs = [r['triangles'] for r in rows]
        ax.loglog([xs[0], xs[-1]], [0.01, 0.01 * xs[-1] / xs[0]], color='gray', lw=0.8, ls='-.', label='linear (k = 1), for reference')
        ax.set_xlabel('triangles (%s remeshed; Fox subdivided for fabricate)' % s['character'])
        ax.set_ylabel('wall seconds')
        ax.set_title('cost against triangle count')
        ax.grid(True, which='both', alpha=0.3)
        ax.legend(fontsize=7, loc='upper left', bbox_to_anchor=(1.02, 1.0))
        p.save(fig, 'scaling.png')
        p.plot_link('scaling.png', 'log-log cost of each stage against triangle count')


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('results')
    ap.add_argument('--out', default=os.path.join(ROOT, 'docs', 'BENCHMARKS.md'))
    ap.add_argument('--plots', default=os.path.join(ROOT, 'docs', 'bench'))
    ap.add_argument('--notes', default=os.path.join(ROOT, 'docs', 'bench', 'NOTES.md'))
    a = ap.parse_args()
    os.makedirs(a.plots, exist_ok=True)
    p = Page(a.results, a.plots, a.out)
    notes = read_notes(a.notes)
    body = Page(a.results, a.plots, a.out)
    body.summary = p.summary
    for key in SECTIONS:
        body.add('## ' + TITLES[key], '')
        {'ingest': ingest, 'weights': weights, 'merge': merge, 'micro': micro, 'evolve': evolve,
         'fabricate': fabricate, 'scaling': scaling}[key](body)
        if notes.get(TITLES[key].lower()):
            body.add('', notes[TITLES[key].lower()])
        body.add('')
    m = load(os.path.join(a.results, 'machine.json')) or {}
    secs = p.sections.values()
    t0 = min((s['start'] for s in secs), default=0)
    t1 = max((s['end'] for s in secs), default=0)
    loads = [float(s['load']) for s in secs]
    last = max(p.sections.values(), key=lambda s: s['end'], default=None)
    p.add('# Benchmarks', '',
          '*Generated by `make bench` (scripts/bench → bench/report.py) — do not edit; the hand-written context is in',
          '[bench/NOTES.md](bench/NOTES.md).*', '',
          '- date: %s' % m.get('date', '?'),
          '- commit: %s%s' % (m.get('commit', '?'), ' (with uncommitted changes)' if m.get('dirty') else ''),
          '- machine: %s cores, %s, %s GB; %s; %s; Release build' % (
              m.get('cores', '?'), m.get('cpu', '?'), m.get('memory_gb', '?'), m.get('os', '?'), m.get('compiler', '?')),
          '- load average (1, 5, 15 min): %s at the start, %s at the end; %s at the end of each section (the machine is shared:'
          % (' '.join(m.get('load_start', ['?'])), last['load'] if last else '?', ', '.join('%s %s' % (k, s['load']) for k, s in p.sections.items())),
          '  with a load above the %s cores, wall times are upper bounds)' % m.get('cores', '?'),
          '- sections ran for %d s in all' % (t1 - t0) + ('' if not loads else ''), '')
    peak = max(loads + [float(x) for x in m.get('load_start', [])[:1]], default=0.0)
    if m.get('cores') and peak > 1.5 * m['cores']:
        p.add('**This run shared the machine** (load average up to %.1f on %d cores): wall times here can be several' % (peak, m['cores']),
              'times a quiet machine\'s; compare CPU times, or the quiet runs in the history paragraphs.', '')
    if notes.get('intro'):
        p.add(notes['intro'], '')
    p.add('| what | target (issue) | measured | details |', '|---|---|---|---|')
    for what, target, measured, link in p.summary:
        p.add('| %s | %s | %s | [%s](%s) |' % (what, target, measured, link.lstrip('#').split('-')[0], link))
    p.add('')
    text = '\n'.join(p.lines + body.lines).rstrip() + '\n'
    if plt is None:
        text = text.replace('# Benchmarks\n', '# Benchmarks\n\n(matplotlib is not installed: no plots; `apt-get install python3-matplotlib`.)\n', 1)
    tmp = a.out + '.tmp'
    with open(tmp, 'w') as f:
        f.write(text)
    os.replace(tmp, a.out)
    print('wrote %s%s' % (a.out, '' if plt is None else ' and plots in ' + a.plots))
    return 0


if __name__ == '__main__':
    sys.exit(main())
