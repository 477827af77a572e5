/**
 * The app's requests to the lab's service: the helpers of net/http.ts (a time limit, retries after a
 * busy 503 or 429, the service's own words on failure), which live below the app because the mesh
 * layer fetches mesh files with them too.
 */
export {
  DEFAULT_TIMEOUT_MS, errorOf, fetchAnswer, MAX_RETRY_AFTER_S, request, RETRIES, ServiceError, serviceMessage,
} from '../net/http';
