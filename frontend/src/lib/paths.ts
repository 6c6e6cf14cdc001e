/** The page where the signed-in user sets up or replaces their authenticator app (TOTP). */
export const AUTHENTICATOR_PATH = "/account/authenticator";
