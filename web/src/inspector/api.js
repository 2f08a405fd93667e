// Fetches primd's JSON, with the page's ?token= as a bearer token when there is one, and turns
// every way a request can fail into a sentence a person can act on.

const token = new URLSearchParams(window.location.search).get('token');

export async function fetchJson(path) {
  const headers = token ? { Authorization: `Bearer ${token}` } : {};
  let response;
  try {
    response = await fetch(path, { headers, cache: 'no-store' });
  } catch (error) {
    throw new Error(`Could not reach primd for ${path}: ${error.message}`);
  }
  if (response.status === 401)
    throw new Error(
      token
        ? `primd refused the token for ${path} (401). Check the ?token= in this page's address.`
        : `primd wants a token for ${path} (401). Open this page as inspector.html?token=YOUR_TOKEN.`,
    );
  if (response.status === 404)
    throw new Error(`primd has no ${path} (404); this daemon may be older than the inspector.`);
  if (!response.ok)
    throw new Error(`primd answered ${path} with ${`${response.status} ${response.statusText}`.trim()}.`);
  try {
    return await response.json();
  } catch (error) {
    throw new Error(`primd's answer to ${path} is not JSON: ${error.message}`);
  }
}
