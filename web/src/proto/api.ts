// REST client of bisnavd API v1 (docs/api.md). Cookie session (same origin) plus the X-CSRF-Token
// header on every non-GET request. Errors come back as ApiError with the server's {code, message}.

export class ApiError extends Error {
  constructor(public readonly status: number, public readonly code: string, message: string, public readonly body: unknown) {
    super(message);
  }
}

export class RestClient {
  private csrf_: string | null = null;

  constructor(private readonly base_ = '/api/v1') {}

  set csrfToken(t: string | null) {
    this.csrf_ = t;
  }

  get csrfToken(): string | null {
    return this.csrf_;
  }

  async get(path: string): Promise<unknown> {
    return this.request('GET', path);
  }

  async post(path: string, body: unknown = {}): Promise<unknown> {
    return this.request('POST', path, body);
  }

  async del(path: string): Promise<unknown> {
    return this.request('DELETE', path);
  }

  async request(method: string, path: string, body?: unknown): Promise<unknown> {
    const headers: Record<string, string> = { Accept: 'application/json' };
    if (body !== undefined) headers['Content-Type'] = 'application/json';
    if (method !== 'GET' && method !== 'HEAD' && this.csrf_) headers['X-CSRF-Token'] = this.csrf_;
    let res: Response;
    try {
      res = await fetch(this.base_ + path, {
        method,
        headers,
        body: body === undefined ? undefined : JSON.stringify(body),
        credentials: 'same-origin',
        cache: 'no-store',
      });
    } catch (e) {
      throw new ApiError(0, 'UNAVAILABLE', 'server unreachable', String(e));
    }
    const text = await res.text();
    let parsed: unknown = null;
    if (text.length > 0) {
      try {
        parsed = JSON.parse(text);
      } catch {
        parsed = text;
      }
    }
    if (!res.ok) {
      const o = (typeof parsed === 'object' && parsed !== null ? parsed : {}) as Record<string, unknown>;
      const code = typeof o.code === 'string' ? o.code : `HTTP_${res.status}`;
      const msg = typeof o.message === 'string' ? o.message : `${method} ${path}: HTTP ${res.status}`;
      throw new ApiError(res.status, code, msg, parsed);
    }
    return parsed;
  }
}

export function errorText(e: unknown): string {
  if (e instanceof ApiError) return e.message;
  if (e instanceof Error) return e.message;
  return String(e);
}
