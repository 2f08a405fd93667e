// SPDX-License-Identifier: MIT
//
// What the page connects to: URL query parameters first (?ws, ?token, ?format, ?crowd,
// ?session with its ?secret), then what primd says of itself. primd serves this page over HTTP
// and streams on another port, named by GET /v1/server; GET /v1/model gives the reach heights
// the goals need.

export const DEFAULT_CROWD = 200;
const FALLBACK_WS_PORT = 8081; // primd's default, for a primd without /v1/server
// A height inside the default model's trained range, for a primd without /v1/model.
const FALLBACK_REACH_M = 0.9;

export function readOptions(search) {
  const q = new URLSearchParams(search);
  let crowd = 0;
  if (q.has('crowd')) {
    const n = Number.parseInt(q.get('crowd'), 10);
    crowd = Number.isFinite(n) ? Math.min(Math.max(n, 0), 1000) : DEFAULT_CROWD;
  }
  return {
    ws: q.get('ws'),
    token: q.get('token'),
    format: q.get('format') === 'json' ? 'json' : 'binary',
    session: q.get('session'),
    secret: q.get('secret'),
    crowd,
  };
}

// {status, body}: body is the parsed JSON of a 200 answer, else null (status 0: no answer).
async function getJson(path, token) {
  try {
    const response = await fetch(path, token ? { headers: { Authorization: `Bearer ${token}` } } : {});
    return { status: response.status, body: response.ok ? await response.json() : null };
  } catch {
    return { status: 0, body: null };
  }
}

// {url, tokenRequired}
export async function discoverStream(options) {
  if (options.ws) return { url: options.ws, tokenRequired: false };
  const { status, body: server } = await getJson('/v1/server', options.token);
  const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
  const port = server?.ws_port ?? FALLBACK_WS_PORT;
  const path = server?.ws_path ?? '/v1/stream';
  // primd answers 401 to a /v1/ request without its token, this one included.
  const tokenRequired = server?.token_required === true || status === 401;
  return { url: `${scheme}://${location.hostname}:${port}${path}`, tokenRequired };
}

// The model's typical reach height, metres: the height of the goals the page sets.
export async function fetchReachHeight(token) {
  const typical = (await getJson('/v1/model', token)).body?.reach_height_m?.typical;
  return Number.isFinite(typical) ? typical : FALLBACK_REACH_M;
}
