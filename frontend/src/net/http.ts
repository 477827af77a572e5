/**
 * Requests to the lab's service, failing with a message a student can read: the service's own (its
 * error shape is `{"error": {"status", "message", "path"?}}`), or that it cannot be reached, or that
 * it did not answer in time. It sits below the app and the mesh layer alike, so that a mesh file is
 * fetched with the same time limit and the same retries as everything else the page asks for.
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
/** A busy service (503) or a client over its share (429) is asked again after its Retry-After, this often… */
export const RETRIES = 2;
/** …when it asks to wait no longer than this: a longer wait is the student's to choose (the message says). */
export const MAX_RETRY_AFTER_S = 10;

function retryAfterSeconds(response: Response): number | null {
  if (response.status !== 503 && response.status !== 429) return null;
  const header = response.headers.get('Retry-After');
  if (header === null || header.trim() === '') return null;
  const value = Number(header);
  return Number.isFinite(value) && value >= 0 && value <= MAX_RETRY_AFTER_S ? value : null;
}

/**
 * `fetch(url, init)` with a time limit for each try, asked again (at most RETRIES times) after the
 * Retry-After of a 503 or 429; every failure to get an answer rejects with a ServiceError.
 */
export async function fetchAnswer(url: string, init: RequestInit = {},
  timeoutMs = DEFAULT_TIMEOUT_MS): Promise<Response> {
  for (let attempt = 0; ; attempt++) {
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
    const wait = retryAfterSeconds(response);
    if (wait === null || attempt >= RETRIES) return response;
    await response.body?.cancel().catch(() => undefined);
    await new Promise((resolve) => setTimeout(resolve, wait * 1000));
  }
}

/** `fetchAnswer`, resolving with an ok answer only; an answer that is not ok rejects with its message. */
export async function request(url: string, init: RequestInit = {}, timeoutMs = DEFAULT_TIMEOUT_MS): Promise<Response> {
  const response = await fetchAnswer(url, init, timeoutMs);
  if (!response.ok) throw await errorOf(response);
  return response;
}
