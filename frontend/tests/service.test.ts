import { afterEach, describe, expect, it, vi } from 'vitest';
import { errorOf, request, RETRIES, serviceMessage, ServiceError } from '../src/app/service';

afterEach(() => { vi.unstubAllGlobals(); });

describe('the service\'s errors', () => {
  it('are read from its JSON error shape', async () => {
    expect(serviceMessage({ error: { status: 422, message: 'lights[0].spot_cutoff: bad' } }))
      .toBe('lights[0].spot_cutoff: bad');
    expect(serviceMessage({ detail: 'x' })).toBeNull();
    const err = await errorOf(new Response(JSON.stringify({ error: { status: 503, message: 'the render pool is full' } }),
      { status: 503 }));
    expect(err).toBeInstanceOf(ServiceError);
    expect(err.message).toBe('the render pool is full');
    expect(err.status).toBe(503);
  });

  it('fall back to the HTTP status when the answer is not the service\'s JSON', async () => {
    const err = await errorOf(new Response('<html>bad gateway</html>', { status: 502, statusText: 'Bad Gateway' }));
    expect(err.message).toBe('the service answered HTTP 502 Bad Gateway');
  });
});

describe('request', () => {
  it('resolves with ok answers only', async () => {
    vi.stubGlobal('fetch', () => Promise.resolve(new Response('{}', { status: 200 })));
    expect((await request('api/x')).status).toBe(200);
    vi.stubGlobal('fetch', () => Promise.resolve(new Response(
      JSON.stringify({ error: { status: 404, message: 'no such thing' } }), { status: 404 })));
    await expect(request('api/x')).rejects.toMatchObject({ message: 'no such thing', status: 404 });
  });

  it('says so when the service cannot be reached', async () => {
    vi.stubGlobal('fetch', () => Promise.reject(new TypeError('Failed to fetch')));
    const err = await request('api/x').catch((e: unknown) => e);
    expect(err).toBeInstanceOf(ServiceError);
    expect((err as ServiceError).status).toBeNull();
    expect((err as ServiceError).message).toMatch(/^the lab's service cannot be reached \(Failed to fetch\)/);
  });

  it('gives up after its time limit', async () => {
    vi.stubGlobal('fetch', (_url: string, init: RequestInit) => new Promise((_resolve, reject) => {
      init.signal?.addEventListener('abort', () => { reject(new DOMException('signal timed out', 'TimeoutError')); });
    }));
    await expect(request('api/x', {}, 20)).rejects.toMatchObject({
      message: 'the service did not answer within 20 ms', status: null });
  });
});

function answer(status: number, retryAfter: string | null, message = 'busy'): Response {
  const headers: Record<string, string> = { 'content-type': 'application/json' };
  if (retryAfter !== null) headers['Retry-After'] = retryAfter;
  return new Response(JSON.stringify(status < 400 ? { ok: true } : { error: { status, message } }),
    { status, headers });
}

describe('requests to a busy service', () => {
  it('ask again after the Retry-After of a 503 or a 429', async () => {
    const fetched = vi.fn()
      .mockResolvedValueOnce(answer(503, '0'))
      .mockResolvedValueOnce(answer(429, '0'))
      .mockResolvedValueOnce(answer(200, null));
    vi.stubGlobal('fetch', fetched);
    const response = await request('api/render', { method: 'POST' });
    expect(response.status).toBe(200);
    expect(fetched).toHaveBeenCalledTimes(3);
  });

  it('give up after RETRIES tries again, with the service\'s message', async () => {
    const fetched = vi.fn().mockImplementation(() => Promise.resolve(answer(503, '0', 'the render pool is busy')));
    vi.stubGlobal('fetch', fetched);
    await expect(request('api/compare')).rejects.toThrow('the render pool is busy');
    expect(fetched).toHaveBeenCalledTimes(RETRIES + 1);
  });

  it('do not wait for long: a long Retry-After, or none, is the answer', async () => {
    for (const [status, retryAfter] of [[429, '60'], [503, null], [500, '0']] as const) {
      const fetched = vi.fn().mockResolvedValueOnce(answer(status, retryAfter, `status ${status}`));
      vi.stubGlobal('fetch', fetched);
      await expect(request('api/code')).rejects.toThrow(`status ${status}`);
      expect(fetched).toHaveBeenCalledTimes(1);
    }
  });
});
