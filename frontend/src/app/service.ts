/**
 * Requests to the lab's service, failing with a message a student can read: the service's own (its
 * error shape is `{"error": {"status", "message", "path"?}}`), or that it cannot be reached, or that
 * it did not answer in time.
 */

/** The message of the service's error shape, or null when `body` is not one. */
export function serviceMessage(body: unknown): string | null {
  const error = (body as { error?: { message?: unknown } } | null)?.error;
  return typeof error?.message === 'string' ? error.message : null;
}

/** A request that failed: `status` is the HTTP status, or null when no answer came. */
export class ServiceError extends Error {
  override name = 'ServiceError';

  constructor(message: string, readonly status: number | null) {
    super(message);
  }
}

/** The ServiceError of an answer that is not ok: its JSON error message, else its HTTP status. */
export async function errorOf(response: Response): Promise<ServiceError> {
  const text = await response.text().catch(() => '');
  let body: unknown = null;
  try {
    body = JSON.parse(text) as unknown;
  } catch {
    // not JSON: a proxy's page, say
  }
  const status = `HTTP ${response.status}${response.statusText ? ` ${response.statusText}` : ''}`;
  return new ServiceError(serviceMessage(body) ?? `the service answered ${status}`, response.status);
}

export const DEFAULT_TIMEOUT_MS = 90_000;

/**
 * `fetch(url, init)` with a time limit, resolving with an ok answer only; every failure rejects
 * with a ServiceError.
 */
export async function request(url: string, init: RequestInit = {}, timeoutMs = DEFAULT_TIMEOUT_MS): Promise<Response> {
  let response: Response;
  try {
    response = await fetch(url, { ...init, signal: AbortSignal.timeout(timeoutMs) });
  } catch (err) {
    if (err instanceof DOMException && err.name === 'TimeoutError') {
      const limit = timeoutMs >= 1000 ? `${Math.round(timeoutMs / 1000)} s` : `${timeoutMs} ms`;
      throw new ServiceError(`the service did not answer within ${limit}`, null);
    }
    const why = err instanceof Error ? err.message : String(err);
    throw new ServiceError(`the lab's service cannot be reached (${why}): check that it is running, then try again`,
      null);
  }
  if (!response.ok) throw await errorOf(response);
  return response;
}
