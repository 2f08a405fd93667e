// Number formats of the page; the report writes null where a value was not finite.

const DASH = '—';

export function percent(q, digits = 1) {
  return q === null || q === undefined ? DASH : `${(q * 100).toFixed(digits)} %`;
}

export function fixed(value, digits, unit = '') {
  return value === null || value === undefined ? DASH : `${value.toFixed(digits)}${unit}`;
}

export function precise(value, digits = 3) {
  return value === null || value === undefined ? DASH : Number(value.toPrecision(digits)).toString();
}
