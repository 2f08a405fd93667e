// SPDX-License-Identifier: MIT
//
// The status panel of index.html: fields filled by name (data-field), and its buttons.

export class Panel {
  constructor(root) {
    this.fields = new Map([...root.querySelectorAll('[data-field]')].map((el) => [el.dataset.field, el]));
    this.root = root;
  }

  // values: {field: text}; only the fields whose text changed are touched.
  set(values) {
    for (const [name, text] of Object.entries(values)) {
      const el = this.fields.get(name);
      if (el && el.textContent !== text) el.textContent = text;
    }
  }

  onButton(action, handler) {
    this.root.querySelector(`[data-action="${action}"]`).addEventListener('click', handler);
  }
}
