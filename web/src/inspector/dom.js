// Small DOM builders, so the sections read as the structure they make.

export function el(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) node.setAttribute(name, value);
  node.append(...children.flat());
  return node;
}

// A table from header labels and rows of cells (strings or nodes).
export function table(headers, rows) {
  return el(
    'table',
    {},
    el('thead', {}, el('tr', {}, headers.map((h) => el('th', { scope: 'col' }, h)))),
    el('tbody', {}, rows.map((row) => el('tr', {}, row.map((cell) => el('td', {}, cell))))),
  );
}

// A term-description list from [term, description] pairs.
export function list(pairs) {
  return pairs.flatMap(([term, description]) => [el('dt', {}, term), el('dd', {}, description)]);
}

// Fills a section's caption and shows the section.
export function reveal(id, caption) {
  const section = document.getElementById(id);
  if (caption !== undefined) document.getElementById(`${id}-caption`).textContent = caption;
  section.hidden = false;
  return section;
}
