// The report's style sheet and script, written to assets/ by `chute report`. The script
// only reorders, hides and fills in elements with textContent: nothing from the store is
// ever parsed as HTML by it.
#include "cli/report_assets.hpp"

namespace chute::cli::report {

const char* const kStyleSheet = R"css(
body { font: 14px/1.4 system-ui, sans-serif; margin: 0; color: #222; }
nav { background: #234; padding: 0.5em 1em; }
nav a { color: #fff; margin-right: 1.5em; text-decoration: none; font-weight: 600; }
main { padding: 1em 1.5em; }
h1 { font-size: 1.4em; } h2 { font-size: 1.15em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #ccd; padding: 2px 8px; text-align: left; vertical-align: top; }
th { background: #eef; }
table.sortable th { cursor: pointer; user-select: none; }
th[aria-sort="ascending"]::after { content: " \25B2"; }
th[aria-sort="descending"]::after { content: " \25BC"; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.finished td.state { color: #060; } tr.failed td.state, tr.damaged td.state { color: #b00; }
tr.stopped td.state, tr.unfinished td.state { color: #a60; }
code, pre { font-family: ui-monospace, monospace; font-size: 12.5px; }
pre { background: #f6f6f8; padding: 0.6em; overflow-x: auto; border: 1px solid #ddd; }
.figures { display: grid; grid-template-columns: repeat(auto-fill, minmax(360px, 1fr));
           gap: 0.5em; }
.figures img { width: 100%; height: 340px; object-fit: contain; border: 1px solid #ddd; }
.filter { margin: 0.5em 0; } .filter input { width: 28em; padding: 3px; }
svg text { font: 11px system-ui, sans-serif; }
svg a text { fill: #124; text-decoration: underline; }
.muted { color: #777; }
)css";

const char* const kScript = R"js(
'use strict';
// Sorting: a click on a header of a table.sortable orders its body rows by that column,
// numerically by the cells' data-v where every cell has one, else by their text.
function sortTable(th) {
  const table = th.closest('table');
  const col = Array.prototype.indexOf.call(th.parentNode.children, th);
  const ascending = th.getAttribute('aria-sort') !== 'ascending';
  for (const other of th.parentNode.children) other.removeAttribute('aria-sort');
  th.setAttribute('aria-sort', ascending ? 'ascending' : 'descending');
  const body = table.tBodies[0];
  const rows = Array.from(body.rows);
  const key = (row) => {
    const cell = row.cells[col];
    const v = cell.getAttribute('data-v');
    if (v !== null && v !== '') return [0, parseFloat(v), ''];
    if (v === '') return [1, 0, ''];  // no value: last either way
    return [0, 0, cell.textContent.trim().toLowerCase()];
  };
  rows.sort((a, b) => {
    const ka = key(a), kb = key(b);
    if (ka[0] !== kb[0]) return ka[0] - kb[0];
    let d = ka[1] - kb[1];
    if (d === 0) d = ka[2] < kb[2] ? -1 : ka[2] > kb[2] ? 1 : 0;
    return ascending ? d : -d;
  });
  for (const r of rows) body.appendChild(r);
}

// Filtering: rows whose text holds every word typed (case-insensitive) stay visible.
function filterTable(input) {
  const table = document.getElementById(input.getAttribute('data-filter-for'));
  const words = input.value.toLowerCase().split(/\s+/).filter((w) => w.length > 0);
  let shown = 0;
  for (const row of table.tBodies[0].rows) {
    const text = row.textContent.toLowerCase();
    const keep = words.every((w) => text.includes(w));
    row.hidden = !keep;
    if (keep) ++shown;
  }
  const count = document.getElementById(input.getAttribute('data-count'));
  if (count) count.textContent = shown + ' of ' + table.tBodies[0].rows.length + ' runs';
}

// The compare link of the index: the runs ticked, in the order they were ticked.
const picked = [];
function pick(box) {
  const i = picked.indexOf(box.value);
  if (box.checked && i < 0) picked.push(box.value);
  if (!box.checked && i >= 0) picked.splice(i, 1);
  const link = document.getElementById('compare-link');
  if (link) {
    link.href = 'compare.html#' + picked.join(',');
    link.textContent = 'compare ' + picked.length + ' selected run' + (picked.length === 1 ? '' : 's');
  }
}

// compare.html: the keys whose values differ between the runs named after '#'.
function drawComparison() {
  const data = JSON.parse(document.getElementById('manifests').textContent);
  const figures = JSON.parse(document.getElementById('pair-pages').textContent);
  const ids = decodeURIComponent(location.hash.slice(1)).split(',').filter((s) => s.length > 0);
  const out = document.getElementById('comparison');
  out.textContent = '';
  const known = ids.filter((id) => id in data.runs);
  const note = document.getElementById('compare-note');
  if (known.length < 2) {
    note.textContent = 'Name two or more runs after # in the address (compare.html#ID1,ID2), ' +
                       'or tick them in the run table.';
    return;
  }
  note.textContent = '';
  const showAll = document.getElementById('show-all').checked;
  const table = document.createElement('table');
  const head = table.createTHead().insertRow();
  const th = document.createElement('th');
  th.textContent = 'key';
  head.appendChild(th);
  for (const id of known) {
    const h = document.createElement('th');
    const a = document.createElement('a');
    a.href = 'runs/' + id + '.html';
    a.textContent = id.slice(0, 12);
    h.appendChild(a);
    head.appendChild(h);
  }
  const body = table.createTBody();
  let differing = 0;
  for (const key of data.keys) {
    const values = known.map((id) => (key in data.runs[id] ? data.runs[id][key] : '-'));
    const differs = values.some((v) => v !== values[0]);
    if (differs) ++differing;
    if (!differs && !showAll) continue;
    const row = body.insertRow();
    row.className = differs ? 'differs' : '';
    row.insertCell().textContent = key;
    for (const v of values) row.insertCell().textContent = v;
  }
  out.appendChild(table);
  const summary = document.createElement('p');
  summary.textContent = differing + ' of ' + data.keys.length + ' keys differ.';
  out.insertBefore(summary, table);
  for (let i = 0; i < known.length; ++i)
    for (let j = i + 1; j < known.length; ++j) {
      const a = known[i].slice(0, 12), b = known[j].slice(0, 12);
      const name = figures.indexOf(a + '-' + b) >= 0 ? a + '-' + b : b + '-' + a;
      if (figures.indexOf(name) < 0) continue;
      const p = document.createElement('p');
      const link = document.createElement('a');
      link.href = 'compare/' + name + '.html';
      link.textContent = 'profiles of ' + name.replace('-', ' and ') + ' (chute diff)';
      p.appendChild(link);
      out.appendChild(p);
    }
}

document.addEventListener('DOMContentLoaded', () => {
  for (const th of document.querySelectorAll('table.sortable thead th'))
    th.addEventListener('click', () => sortTable(th));
  for (const input of document.querySelectorAll('input[data-filter-for]')) {
    input.addEventListener('input', () => filterTable(input));
    filterTable(input);
  }
  for (const box of document.querySelectorAll('input.pick'))
    box.addEventListener('change', () => pick(box));
  if (document.getElementById('manifests')) {
    document.getElementById('show-all').addEventListener('change', drawComparison);
    window.addEventListener('hashchange', drawComparison);
    drawComparison();
  }
});
)js";

}  // namespace chute::cli::report
