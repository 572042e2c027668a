// Calls the generated types must refuse (client.test.mjs expects tsc to fail on each line
// marked WRONG, and on no other): an id of the wrong type, a configuration value the
// description does not allow, a route the service does not have, a field a run does not have.
import createClient from 'openapi-fetch';
import type { paths } from './api.js';

const client = createClient<paths>({ baseUrl: 'http://127.0.0.1:1' });

export async function wrong() {
  await client.GET('/runs/{id}', { params: { path: { id: 'one' } } }); // WRONG: id is an integer
  await client.POST('/jobs', { body: { preset: 'no-such-preset' } }); // WRONG: preset is an enum
  await client.GET('/runs/{id}/nothing', {}); // WRONG: no such route
  const run = await client.GET('/runs/{id}', { params: { path: { id: 1 } } });
  return run.data?.no_such_field; // WRONG: not a field of Run
}
