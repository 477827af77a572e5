import { afterEach, describe, expect, it, vi } from 'vitest';
import { RETRIES, request } from '../src/app/service';

function answer(status: number, retryAfter: string | null, message = 'busy'): Response {
  const headers: Record<string, string> = { 'content-type': 'application/json' };
  if (retryAfter !== null) headers['Retry-After'] = retryAfter;
  return new Response(JSON.stringify(status < 400 ? { ok: true } : { error: { status, message } }),
    { status, headers });
}

describe('requests to a busy service', () => {
  afterEach(() => { vi.unstubAllGlobals(); });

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
