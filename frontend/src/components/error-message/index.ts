export { ErrorMessage, TOTP_REQUIRED } from "./error-message";
