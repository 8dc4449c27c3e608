// Node-side REST client for the e2e suite: logs in like the browser (cookie + CSRF token) to read
// GET /api/v1/state independently of the UI and to create the test users.
export class ApiSession {
  constructor(base) {
    this.base = base;
    this.cookie = '';
    this.csrf = '';
  }

  async login(username, password) {
    const r = await fetch(`${this.base}/api/v1/auth/login`, {
      method: 'POST', headers: { 'Content-Type': 'application/json', Origin: this.base },
      body: JSON.stringify({ username, password }),
    });
    if (!r.ok) throw new Error(`login ${username}: HTTP ${r.status} ${await r.text()}`);
    const setCookie = r.headers.get('set-cookie') ?? '';
    this.cookie = setCookie.split(';')[0];
    const me = await r.json();
    this.csrf = me.csrfToken ?? '';
    return me;
  }

  async call(method, path, body) {
    const headers = { Cookie: this.cookie, Origin: this.base };
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    if (method !== 'GET') headers['X-CSRF-Token'] = this.csrf;
    const r = await fetch(`${this.base}/api/v1${path}`, { method, headers, body: body === undefined ? undefined : JSON.stringify(body) });
    const text = await r.text();
    let json = null;
    try { json = JSON.parse(text); } catch { json = text; }
    return { status: r.status, json };
  }

  async state() {
    const r = await this.call('GET', '/state');
    if (r.status !== 200) throw new Error(`GET /state: HTTP ${r.status} ${JSON.stringify(r.json)}`);
    return r.json;
  }

  /** Polls GET /state until pred(state) is true; returns the state or throws with the last one. */
  async waitState(pred, timeoutMs, what) {
    const t0 = Date.now();
    let last = null;
    while (Date.now() - t0 < timeoutMs) {
      last = await this.state();
      if (pred(last)) return last;
      await new Promise((r) => setTimeout(r, 100));
    }
    throw new Error(`timeout (${timeoutMs} ms) waiting for ${what}; last mission=${JSON.stringify(last?.mission)} velocity=${JSON.stringify(last?.velocity)} controlLaw=${JSON.stringify(last?.controlLaw)}`);
  }
}
